#!/usr/bin/env bash
# Sleeping's cost on the default scene: seed 1 run to rest with and without sleeping, the two at
# once (one per core, so both see the same host), into OUT (default results/bench/sleep):
# each run's `uq sim --json` output and `/usr/bin/time` line, and summary.json with their CPU
# seconds, particle-steps, the share asleep and the ratio per particle-step. Run it on an idle
# 2-core machine (docs/performance.md, "Sleeping").
#
#   scripts/bench-sleep.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
uq=${UQ:-target/debug/uq}
[ -x "$uq" ] || { echo "bench-sleep.sh: $uq not found; run cargo build first (or set UQ=)" >&2; exit 2; }
out=${1:-results/bench/sleep}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
scene=studies/scenes/repose-box.toml
# the sleep settings of studies/table2-placement-sleep.toml
sleep_sets=(--set sleep.speed=0.01 --set sleep.distance=5e-6 --set sleep.time=0.05)
/usr/bin/time -f "%U %S %e" -o "$tmp/awake.time" "$uq" sim "$scene" --seed 1 --json > "$tmp/awake.json" &
/usr/bin/time -f "%U %S %e" -o "$tmp/asleep.time" "$uq" sim "$scene" --seed 1 --json "${sleep_sets[@]}" > "$tmp/asleep.json" &
wait
python3 - "$tmp" "$*" > "$tmp/summary.json" <<'PY'
import datetime, json, os, subprocess, sys
tmp, args = sys.argv[1:]
model = next(l.split(":", 1)[1].strip() for l in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines() if l.startswith("Model name"))
runs = {}
for name in ("awake", "asleep"):
    r = json.load(open(f"{tmp}/{name}.json"))
    u, s, e = map(float, open(f"{tmp}/{name}.time").read().split()[-3:])
    runs[name] = {"cpu_s": u + s, "wall_s": e, "particle_steps": r["particle_steps"],
                  "asleep_particle_steps": r["asleep_particle_steps"], "status": r["status"], "angle_deg": r["angle_deg"]}
a, b = runs["awake"], runs["asleep"]
summary = {"command": f"scripts/bench-sleep.sh {args}".strip(), "date": datetime.date.today().isoformat(),
           "machine": f"{model}, {os.cpu_count()} vCPU", "runs": runs,
           "asleep_share": b["asleep_particle_steps"] / b["particle_steps"],
           "speedup_per_particle_step": (a["cpu_s"] / a["particle_steps"]) / (b["cpu_s"] / b["particle_steps"])}
print(json.dumps(summary, indent=1, sort_keys=True))
PY
mkdir -p "$out"
for f in awake.json asleep.json awake.time asleep.time summary.json; do cp "$tmp/$f" "$out/$f.tmp"; mv "$out/$f.tmp" "$out/$f"; done
cat "$out/summary.json"
