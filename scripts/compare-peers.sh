#!/usr/bin/env bash
# uq against LAMMPS and LIGGGHTS on uq's default repose box, on this machine, in one invocation.
#
#   scripts/compare-peers.sh [--quick] [--rounds N] [--seed S] [--span fixed|uq|FILL,DISCHARGE] [--study DIR]... [--out DIR]
#
# 1. Installs LAMMPS and LIGGGHTS from Debian if `lmp` / `liggghts` are missing (timed).
# 2. Takes uq's initial placement (seed S) and dt from `uq sim`, and the contact constants from
#    the scene file (scripts/peers/peers.py derives them a second time from docs/physics.md's formulas).
# 3. Checks the physics first: a head-on collision of two spheres in each peer must give the
#    requested restitution (force clamped at zero) within uq's own tolerance at t_c/20 (1 %);
#    uq's figure is `uq verify`'s. Exits 1 if a peer fails.
# 4. Runs uq, LAMMPS, LIGGGHTS, uq again, alternately (N rounds): uq until the heap rests (its own rule),
#    the peers for a fixed time (fill 0.6 s + gate lift 0.5 s + open 1.0 s), and prints
#    particle-steps per CPU second (user + sys of the process: the machine may be shared), the
#    ratios, the wall time of each whole run and the angle each code measured (the peers' final
#    state measured by studies/lammps/repose_angle.py, uq's method).
#    --span uq: the peers run instead for the simulated time uq needed in the same round (its
#    settle time as the fill, its discharge time as lift + open): what a peer deck that stopped
#    at the same moment of rest would cost, so "time to the answer" compares like with like
#    (a fixed-time run of 2.1 s ends before the heap rests; see docs/performance.md).
#    --span FILL,DISCHARGE (seconds): the peers run a fill of FILL s and a discharge of
#    DISCHARGE s (lift included): a fixed time chosen to bring every run of a study to rest, e.g.
#    its longest settle and discharge (docs/performance.md, "Time to the answer of a study").
#    --study DIR (repeatable, a results folder of the default scene): the span is the studies'
#    longest settle and discharge (unless --span is given), and the summary adds each study's
#    time to the answer (scripts/peers/study_time.py).
# --quick: a 100-sphere box and a few thousand steps: checks that everything still runs (CI);
# its figures mean nothing.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PEERS=$ROOT/scripts/peers
SCENE=$ROOT/studies/scenes/repose-box.toml
UQ=${UQ:-$ROOT/target/debug/uq}
cmdline="scripts/compare-peers.sh $*"
quick=0 rounds=1 seed=1 out="" span=fixed span_given=0 studies=()
while [ $# -gt 0 ]; do
  case $1 in
    --quick) quick=1 ;;
    --rounds) rounds=$2; shift ;;
    --seed) seed=$2; shift ;;
    --out) out=$2; shift ;;
    --study) studies+=("$2"); shift ;;
    --span) span=$2; span_given=1; shift
      case $span in fixed|uq) ;;
        *) python3 -c "import sys; f, d = map(float, sys.argv[1].split(',')); assert f > 0 and d > 0.5" "$span" 2> /dev/null \
             || { echo "compare-peers.sh: --span $span: allowed values are fixed, uq, or FILL,DISCHARGE in seconds (FILL > 0, DISCHARGE > 0.5, the gate's lift)" >&2; exit 2; } ;;
      esac ;;
    *) echo "compare-peers.sh: unknown argument $1 (allowed: --quick, --rounds N, --seed S, --span fixed|uq|FILL,DISCHARGE, --study DIR, --out DIR)" >&2; exit 2 ;;
  esac
  shift
done
[ -x "$UQ" ] || { echo "compare-peers.sh: $UQ not found; run cargo build first (or set UQ=)" >&2; exit 2; }
if [ ${#studies[@]} -gt 0 ] && [ $span_given = 0 ] && [ $quick = 0 ]; then
  span=$(python3 "$ROOT/scripts/peers/study_time.py" span "$UQ" "${studies[@]}")
  echo "the studies' longest settle and discharge: --span $span"
fi
out=${out:-$(mktemp -d /tmp/compare-peers.XXXXXX)}
mkdir -p "$out"
echo "compare-peers: results in $out"

# ---- 1. the peers ----
for pair in lammps:lmp liggghts:liggghts; do
  pkg=${pair%%:*} bin=${pair##*:}
  if ! command -v "$bin" > /dev/null; then
    t0=$(date +%s.%N)
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$pkg" > "$out/apt-$pkg.log"
    echo "installed $pkg in $(echo "$(date +%s.%N) - $t0" | bc) s"
  fi
done

# ---- 2. the scene: uq's placement and dt ----
if [ $quick = 1 ]; then
  # Overrides in an order the scene's checks accept (rest.hold must fit in each time limit).
  sets=(--set particles.count=100 --set fill.top=0.08 --set rest.check_interval=0.002 --set rest.hold=0.01 --set fill.time_limit=0.05 --set discharge.time_limit=0.02)
  t_fill=0.01 t_lift=0.005 t_open=0.005
else
  sets=()
  t_fill=0.6 t_lift=0.5 t_open=1.0
fi
"$UQ" sim "$SCENE" --seed "$seed" --json "${sets[@]}" --set rest.check_interval=0.001 --set rest.hold=0.001 --set fill.time_limit=0.002 \
  --vtk "$out/placement" --vtk-every 1000 > "$out/placement.json"
dt=$(python3 -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['dt_s']))" "$out/placement.json")
rho=$(python3 -c "import sys,tomllib; print(tomllib.load(open(sys.argv[1],'rb'))['particles']['density'])" "$SCENE")
read -r -a vars <<< "$(python3 "$PEERS/peers.py" vars "$SCENE" "$dt")"
echo "dt = $dt s (uq's t_c/n_c)"

# ---- 3. the physics check: binary-collision restitution ----
e_req=$(python3 -c "import sys,tomllib; print(tomllib.load(open(sys.argv[1],'rb'))['pp']['restitution'])" "$SCENE")
e_uq=$("$UQ" verify --only collision --json | python3 -c "
import json,sys
print(next(r['measured'] for r in json.load(sys.stdin) if r['name'].startswith('restitution sphere-sphere e=0.809 dt=t_c/20')))")
printf '%-9s restitution %.6f (requested %s; worst of 8 onset phases, uq verify)\n' uq "$e_uq" "$e_req"
read -r -a cvars <<< "$(python3 "$PEERS/peers.py" collision "$SCENE" "$dt") -var V 0.25"
fail=0
for peer in lammps:lmp liggghts:liggghts; do
  name=${peer%%:*} bin=${peer##*:}
  (cd "$out" && "$bin" -in "$PEERS/collision-$name.in" "${cvars[@]}" -log "collision-$name.log" > "collision-$name.out" 2>&1)
  e=$(sed -n 's/^restitution = //p' "$out/collision-$name.out")
  ok=$(python3 -c "print('pass' if abs($e - $e_req) <= 0.01 * $e_req else 'FAIL')")
  printf '%-9s restitution %.6f (requested %s, tolerance 1 %%) %s\n' "$name" "$e" "$e_req" "$ok"
  [ "$ok" = pass ] || fail=1
done
[ $fail = 0 ] || { echo "compare-peers: a peer does not reproduce the restitution; no comparison" >&2; exit 1; }

# ---- 4. the runs, alternately ----
floor_end=$(python3 -c "import sys,tomllib; b=tomllib.load(open(sys.argv[1],'rb'))['box']; print(b['length']+(b['lip_thickness'] if b['lip_height']>0 else 0))" "$SCENE")
results=$out/runs.tsv
: > "$results"
timed() { /usr/bin/time -f "%U %S %e" -o "$1" "${@:2}"; }
# uq's run of a round, into the folder $1, and its row of runs.tsv.
run_uq() {
  local d=$1; mkdir -p "$d"
  timed "$d/time" "$UQ" sim "$SCENE" --seed "$seed" --json "${sets[@]}" > "$d/result.json"
  python3 - "$d" uq "$results" <<'PY'
import json, sys
d, code, res = sys.argv[1:]
u, s, e = map(float, open(f"{d}/time").read().split()[-3:])
r = json.load(open(f"{d}/result.json"))
# A run that reuses a settled placement (every run of a parameter study but the first) is this
# run's discharge stage alone: its CPU seconds, split off by the stage's share of the wall time.
reused = (u + s) * r["wall_discharge_s"] / r["wall_s"]
open(res, "a").write(f"{code}\t{r['particle_steps']:.0f}\t{u + s:.3f}\t{e:.3f}\t{r['angle_deg']}\t{r['status']} after {r['sim_time_s']:.3f} s\t{reused:.3f}\n")
PY
}
for round in $(seq 1 "$rounds"); do
  d=$out/round$round/uq
  run_uq "$d"
  if [ "$span" = uq ]; then
    # uq's settle becomes the peers' fill, its discharge their lift + open (the lift as before).
    read -r t_fill t_open <<< "$(python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(r['sim_settle_s'], max(r['sim_discharge_s'] - float(sys.argv[2]), 0.0))" "$d/result.json" "$t_lift")"
    note="uq's span"
  elif [ "$span" != fixed ]; then
    read -r t_fill t_open <<< "$(python3 -c "import sys; f, d = map(float, sys.argv[1].split(',')); print(f, d - float(sys.argv[2]))" "$span" "$t_lift")"
    note=$(printf 'fixed %.4g + %g + %.4g s' "$t_fill" "$t_lift" "$t_open")
  else
    note="fixed time"
  fi
  for peer in lammps:lmp liggghts:liggghts; do
    name=${peer%%:*} bin=${peer##*:}
    d=$out/round$round/$name; mkdir -p "$d"
    types=1; [ "$name" = liggghts ] && types=2
    python3 "$PEERS/peers.py" placement "$out"/placement/particles_00000.vtp "$d/placement.data" "$rho" $types
    python3 "$PEERS/peers.py" meshes "$SCENE" "$d"
    (cd "$d" && timed time "$bin" -in "$PEERS/repose-$name.in" "${vars[@]}" -var T_FILL $t_fill -var T_LIFT $t_lift -var T_OPEN $t_open -log log > out.txt 2>&1)
    printf 'status = ok\nfloor_end = %s\n' "$floor_end" > "$d/status.txt"
    python3 "$ROOT/studies/lammps/repose_angle.py" "$d/final.dump" "$d/status.txt" "$d/angle.json"
    python3 - "$d" "$name" "$results" "$PEERS" "$note" <<'PY'
import json, subprocess, sys
d, code, res, peers, note = sys.argv[1:]
u, s, e = map(float, open(f"{d}/time").read().split()[-3:])
steps = subprocess.run([sys.executable, f"{peers}/peers.py", "loop", f"{d}/log"], capture_output=True, text=True, check=True).stdout.split()[0]
a = json.load(open(f"{d}/angle.json"))
open(res, "a").write(f"{code}\t{steps}\t{u + s:.3f}\t{e:.3f}\t{a['angle_deg']}\t{note}\t-\n")
PY
  done
  # uq again after the peers: its run is a quarter of the round's time, so a slow or fast spell
  # of the host weighs on it most; two runs a round, before and after, halve that.
  run_uq "$out/round$round/uq-after"
done

python3 - "$results" <<'PY'
import sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])]
rate = {}
for code, steps, cpu, wall, angle, note, reused in rows:
    rate.setdefault(code, []).append(float(steps) / float(cpu))
print(f"\n{'code':9} {'particle-steps':>15} {'CPU s':>9} {'wall s':>9} {'M p-steps/CPU s':>16} {'angle deg':>10}  run")
for code, steps, cpu, wall, angle, note, reused in rows:
    a = f"{float(angle):.2f}" if angle not in ("None", "null") else "-"
    print(f"{code:9} {float(steps):15.4g} {float(cpu):9.2f} {float(wall):9.2f} {float(steps) / float(cpu) / 1e6:16.2f} {a:>10}  {note}")
mean = {k: sum(v) / len(v) for k, v in rate.items()}
for peer in ("lammps", "liggghts"):
    if peer in mean:
        print(f"uq / {peer}: {mean['uq'] / mean[peer]:.2f}x particle-steps per CPU second")
cpu = {}
for code, steps, c, wall, angle, note, reused in rows:
    cpu.setdefault(code, []).append(float(c))
uq_reused = [float(r[6]) for r in rows if r[0] == "uq"]
mean_cpu = {k: sum(v) / len(v) for k, v in cpu.items()}
for peer in ("lammps", "liggghts"):
    if peer in cpu:
        how = next(r[5] for r in rows if r[0] == peer)
        how = "run over uq's simulated span" if how == "uq's span" else how.replace("fixed time", "fixed-time") + " run"
        reuse = f"{mean_cpu[peer] / (sum(uq_reused) / len(uq_reused)):.2f}x" if sum(uq_reused) > 0 else "-"
        print(f"time to the answer, {peer} {how} / uq whole run: {mean_cpu[peer] / mean_cpu['uq']:.2f}x (CPU s, means per run); "
              f"/ uq with a reused placement (its discharge stage): {reuse}")
PY
if [ ${#studies[@]} -gt 0 ]; then
  python3 "$PEERS/study_time.py" report "$UQ" "$out" "${studies[@]}"
fi
if [ $quick = 0 ]; then
  # the figures as JSON, round by round and over the rounds (docs/performance.md cites them)
  python3 "$PEERS/bench_summary.py" "$UQ" "$out" "$cmdline" "${studies[@]}" > "$out/summary.json.tmp"
  mv "$out/summary.json.tmp" "$out/summary.json"
  echo "compare-peers: $out/summary.json"
fi
