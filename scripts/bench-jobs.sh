#!/usr/bin/env bash
# What a second worker gives: a 20-run copy of studies/quick.toml with 40 spheres (every run its
# own placement), planned afresh and run with --jobs 1 and --jobs 2 alternately, ROUNDS times,
# into OUT (default results/bench/jobs): summary.json with each round's wall and CPU seconds and
# whether the two folders' angles agree bit for bit. Run it on an idle 2-core machine
# (docs/performance.md, "Two workers against one").
#
#   scripts/bench-jobs.sh [ROUNDS] [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
uq=${UQ:-target/debug/uq}
[ -x "$uq" ] || { echo "bench-jobs.sh: $uq not found; run cargo build first (or set UQ=)" >&2; exit 2; }
rounds=${1:-3}
out=${2:-results/bench/jobs}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed -e 's|^name = "quick"|name = "batch20"|' -e 's|^scene = .*|scene = "'"$PWD"'/studies/scenes/repose-box.toml"|' \
    -e 's|^n = 10|n = 20|' -e 's|^count = 200|count = 40|' studies/quick.toml > "$tmp/batch20.toml"
: > "$tmp/rows.tsv"
for r in $(seq 1 "$rounds"); do
  for jobs in 1 2; do
    d=$tmp/r$r-j$jobs
    "$uq" plan "$tmp/batch20.toml" --out "$d" > /dev/null
    /usr/bin/time -f "%U %S %e" -o "$d.time" "$uq" run "$d" --jobs $jobs > /dev/null 2>&1
    "$uq" status "$d" --rows > "$d.rows"
    echo -e "$r\t$jobs\t$(cat "$d.time")\t$d.rows" >> "$tmp/rows.tsv"
  done
done
python3 - "$tmp/rows.tsv" "$rounds" > "$tmp/summary.json" <<'PY'
import datetime, json, os, subprocess, sys
rows_file, rounds = sys.argv[1:]
model = next(l.split(":", 1)[1].strip() for l in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines() if l.startswith("Model name"))
by = {}
for line in open(rows_file):
    r, jobs, u, s, e, path = line.split()
    angles = [json.loads(l).get("angle_deg") for l in open(path) if l.strip()]
    by.setdefault(int(r), {})[int(jobs)] = {"wall_s": float(e), "cpu_s": float(u) + float(s), "angles": angles}
out = []
for r, j in sorted(by.items()):
    out.append({"round": r, "jobs_1": {k: v for k, v in j[1].items() if k != "angles"},
                "jobs_2": {k: v for k, v in j[2].items() if k != "angles"},
                "wall_ratio": j[2]["wall_s"] / j[1]["wall_s"], "same_angles": j[1]["angles"] == j[2]["angles"],
                "runs": len(j[1]["angles"])})
ratios = [o["wall_ratio"] for o in out]
print(json.dumps({"command": f"scripts/bench-jobs.sh {rounds}", "date": datetime.date.today().isoformat(),
                  "machine": f"{model}, {os.cpu_count()} vCPU", "rounds": out,
                  "wall_ratio": {"min": min(ratios), "max": max(ratios)}}, indent=1, sort_keys=True))
PY
mkdir -p "$out"
cp "$tmp/summary.json" "$out/summary.json.tmp" && mv "$out/summary.json.tmp" "$out/summary.json"
cat "$out/summary.json"
