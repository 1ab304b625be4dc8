#!/usr/bin/env bash
# uq's rolling resistance against LIGGGHTS (`rolling_friction epsd`) and LAMMPS (`rolling sds`):
# one contact with a known answer, then the rolling-calibration scene against uq's committed rows.
#
#   scripts/compare-rolling.sh [--quick] [--mu-r "0.025 0.05"] [--eta-r "0.3"] [--placements N]
#                              [--codes "lammps liggghts"] [--uq-sds DIR] [--uq-peer-friction] [--out DIR]
#                              [--no-runs]
#
# 1. One contact (scripts/peers/rolling_contact.py, decks rolling-contact-{lammps,liggghts}.in):
#    a sphere spun on a held sphere under a fixed normal load; each peer's torque history against
#    uq's law in closed form and stepped as the peer steps it. Exits 1 if a peer's torque departs
#    from uq's law by more than 1e-9 of the limit torque. Then the cases with a dashpot again at a
#    tenth of the time step (one-contact-fine/): the closed form's difference shrinks with it.
# 2. The scene: studies/scenes/repose-box.toml with the fixed inputs of studies/rolling-damping.toml
#    (1200 spheres, taller fill, 12 s discharge, the table-2 materials, no rolling resistance on
#    the walls). For each placement P (1..N), mu_r and eta_r: uq's initial placement of that
#    placement's seed (`uq sim --seed`, the seed the study's rows record; checked once per
#    placement by a uq settle that must take the time the rows record, placement-check.txt,
#    about a CPU minute), then LAMMPS sds
#    (scripts/peers/rolling-lammps.in) and LIGGGHTS epsd (rolling-liggghts.in), one at a time
#    under `nice -n 10`, each until uq's rest rule holds (or uq's time limits). The angle is
#    measured from the final state by studies/lammps/repose_angle.py (uq's estimator).
# 3. The table (runs.tsv) puts each peer run beside uq's row of the same cell: uq epsd from
#    results/rolling-damping (every cell; its eta_r = 0 cells are the sds law's as well) and uq sds
#    from --uq-sds (default results/rolling-damping-sds) where that folder has the row.
#
# --uq-peer-friction: after the peer runs, uq again for each of their cells with the peers' single
#    friction coefficient (dynamic friction = static, in the run's and the fill's materials) under
#    that peer's law, from the same placement: uq as the peers see the materials (runs/uq1mu-*).
# --no-runs: the one-contact check, then the table and summary from the cells already run.
# Resumable: a cell whose folder holds result.json is not run again; rerun the same command for
# the missing cells (the table is remade from every finished cell). --out defaults to
# results/rolling-peers (--quick: a fresh folder under /tmp).
# --quick: 100 spheres and a few thousand steps per stage, mu_r 0.05 only: checks that every step
# still runs (CI); its scene figures mean nothing (the one-contact check is the real one).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PEERS=$ROOT/scripts/peers
SCENE=$ROOT/studies/scenes/repose-box.toml
STUDY=$ROOT/studies/rolling-damping.toml
UQ=${UQ:-$ROOT/target/debug/uq}
runs=1 failed=0 peer_friction=0 quick=0 mus="0.025 0.05" etas="0.3" nplace=1 codes="lammps liggghts" out="" uq_sds=$ROOT/results/rolling-damping-sds
cmdline="scripts/compare-rolling.sh$(printf " %q" "$@")"
while [ $# -gt 0 ]; do
  case $1 in
    --quick) quick=1 ;;
    --mu-r) mus=$2; shift ;;
    --eta-r) etas=$2; shift ;;
    --placements) nplace=$2; shift ;;
    --codes) codes=$2; shift ;;
    --uq-sds) uq_sds=$2; shift ;;
    --uq-peer-friction) peer_friction=1 ;;
    --no-runs) runs=0 ;;
    --out) out=$2; shift ;;
    *) echo "compare-rolling.sh: unknown argument $1 (allowed: --quick, --mu-r LIST, --eta-r LIST, --placements N, --codes LIST, --uq-sds DIR, --uq-peer-friction, --out DIR, --no-runs)" >&2; exit 2 ;;
  esac
  shift
done
[ -x "$UQ" ] || { echo "compare-rolling.sh: $UQ not found; run cargo build first (or set UQ=)" >&2; exit 2; }
for bin in lmp liggghts; do
  command -v $bin > /dev/null || { echo "compare-rolling.sh: $bin not found (Debian packages lammps, liggghts)" >&2; exit 2; }
done
for c in $codes; do
  case $c in lammps|liggghts) ;; *) echo "compare-rolling.sh: --codes: $c is not lammps or liggghts" >&2; exit 2 ;; esac
done
if [ $quick = 1 ]; then
  [ -n "$out" ] || out=$(mktemp -d /tmp/compare-rolling.XXXXXX)
  mus=0.05 nplace=1
  # Overrides in an order the scene's checks accept (rest.hold must fit in each time limit).
  qsets=(--set particles.count=100 --set fill.top=0.08 --set rest.check_interval=0.002 --set rest.hold=0.01 --set fill.time_limit=0.05 --set discharge.time_limit=0.02)
  deck_over=(CHK=0.002 T_FILL_MAX=0.01 T_OPEN_MAX=0.01)
else
  out=${out:-$ROOT/results/rolling-peers}
  qsets=()
  deck_over=()
fi
mkdir -p "$out"
echo "compare-rolling: results in $out"
read -r -a sets <<< "$(python3 "$PEERS/rolling_peers.py" sets "$STUDY")"
python3 "$PEERS/rolling_peers.py" scene "$SCENE" "$STUDY" "$out/scene.toml"
epsd_dir=$ROOT/results/rolling-damping

# ---- uq's placement of a placement index, and dt ----
placement() {  # $1 = placement index: prints the folder holding its t = 0 snapshot
  local p=$1 d=$out/placements/p$1
  if [ ! -f "$d/placement.json" ]; then
    local seed
    seed=$(python3 "$PEERS/rolling_peers.py" seed "$UQ" "$epsd_dir" "$p")
    mkdir -p "$d"
    "$UQ" sim "$SCENE" --seed "$seed" --json "${sets[@]}" "${qsets[@]}" --set rest.check_interval=0.001 --set rest.hold=0.001 \
      --set fill.time_limit=0.002 --vtk "$d/vtk" --vtk-every 1000 > "$d/placement.tmp" && mv "$d/placement.tmp" "$d/placement.json"
    echo "$seed" > "$d/seed"
  fi
  echo "$d"
}
# The placement is the study's: uq from this seed and the study's inputs settles in exactly the
# simulated time the study's row records (one uq settle, ~1 CPU min, once per placement).
check_placement() {  # $1 = placement index
  local p=$1 f=$out/placement-check.txt
  [ $quick = 0 ] || return 0
  grep -q "^placement $p " "$f" 2> /dev/null && return 0
  local dp seed mine theirs
  dp=$(placement "$p")
  seed=$(cat "$dp/seed")
  mine=$(nice -n 10 "$UQ" sim "$SCENE" --seed "$seed" --json "${sets[@]}" --set discharge.time_limit=0.6 \
    | python3 -c "import json,sys; print(repr(json.load(sys.stdin)['sim_settle_s']))")
  theirs=$(python3 "$PEERS/rolling_peers.py" settle "$UQ" "$epsd_dir" "$seed")
  echo "placement $p seed $seed: uq sim settles in $mine s, the study's rows record $theirs s: $([ "$mine" = "$theirs" ] && echo same || echo DIFFERENT)" >> "$f"
}
d1=$(placement 1)
dt=$(python3 -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['dt_s']))" "$d1/placement.json")
echo "dt = $dt s (uq's t_c/n_c)"

# ---- 1. one contact ----
echo "one contact: a sphere spun on a held sphere, fixed normal load (LAMMPS sds, LIGGGHTS epsd against uq)"
python3 "$PEERS/rolling_contact.py" "$out/scene.toml" "$dt" "$out/one-contact" | tee "$out/one-contact.txt"
python3 - "$out/one-contact/one-contact.tsv" <<'PY'
import csv, sys
bad = [r for r in csv.DictReader(open(sys.argv[1]), delimiter="\t") if float(r["max_dtorque_over_limit"]) > 1e-9]
for r in bad:
    print(f"compare-rolling: {r['peer']} {r['law']} mu_r {r['mu_r']} eta_r {r['eta_r']}: torque departs from uq's law by {r['max_dtorque_over_limit']} of the limit", file=sys.stderr)
sys.exit(1 if bad else 0)
PY
if [ $quick = 0 ]; then
  # The same at a tenth of the step: the closed form's difference is the step's (first order).
  dt_fine=$(python3 -c "import sys; print(repr(float(sys.argv[1]) / 10))" "$dt")
  echo "one contact at dt = $dt_fine s"
  python3 "$PEERS/rolling_contact.py" "$out/scene.toml" "$dt_fine" "$out/one-contact-fine" 0.025:0.3 0.05:0.3 | tee "$out/one-contact-fine.txt"
fi

# ---- 2. the scene, one peer run at a time ----
floor_end=$(python3 -c "import sys,tomllib; b=tomllib.load(open(sys.argv[1],'rb'))['box']; print(b['length']+(b['lip_thickness'] if b['lip_height']>0 else 0))" "$out/scene.toml")
for p in $(seq 1 "$nplace"); do
  dp=$(placement "$p")
  check_placement "$p"
  for mu in $mus; do
    for eta in $etas; do
      for code in $codes; do
        d=$out/runs/$code-mu$mu-eta$eta-p$p
        [ -f "$d/result.json" ] && continue
        [ $runs = 1 ] || continue
        mkdir -p "$d"
        echo "$cmdline" > "$d/cmd"
        types=1; [ $code = liggghts ] && types=2
        # The gate lifts until its lower edge clears the settled fill (uq's settled height, 0.26 m
        # in every placement of the study, plus gate.clearance): 0.6 s at 0.5 m/s.
        t_lift=0.6; [ $quick = 1 ] && t_lift=0.004
        # The domain holds the lifted gate (its top at the wall height plus the lift): LIGGGHTS
        # stops when a mesh leaves it.
        zhi=$(python3 -c "import sys,tomllib; s=tomllib.load(open(sys.argv[1],'rb')); print(s['box']['wall_height'] + float(sys.argv[2]) * s['gate']['speed'] + 0.05)" "$out/scene.toml" $t_lift)
        python3 "$PEERS/peers.py" placement "$dp"/vtk/particles_00000.vtp "$d/placement.data" \
          "$(python3 -c "import sys,tomllib; print(tomllib.load(open(sys.argv[1],'rb'))['particles']['density'])" "$out/scene.toml")" $types "$zhi"
        [ $code = liggghts ] && python3 "$PEERS/peers.py" meshes "$out/scene.toml" "$d"
        read -r -a vars <<< "$(python3 "$PEERS/rolling_peers.py" vars "$out/scene.toml" "$dt" "$mu" "$eta" $code $t_lift "${deck_over[@]}")"
        bin=lmp; [ $code = liggghts ] && bin=liggghts
        echo "$(date -u +%H:%M:%S) $code mu_r $mu eta_r $eta placement $p ..."
        if ! (cd "$d" && /usr/bin/time -f "%U %S %e" -o time nice -n 10 $bin -in "$PEERS/rolling-$code.in" "${vars[@]}" -log log > out.txt 2>&1); then
          # Left without result.json: a rerun tries the cell again; the other cells go on.
          echo "compare-rolling: $code failed in $d: $(grep -m1 ERROR "$d/out.txt" || tail -1 "$d/out.txt")" >&2
          failed=1
          continue
        fi
        st=not_settled; grep -q "^REST discharge ok" "$d/log" && st=ok
        printf 'status = %s\nfloor_end = %s\n' "$st" "$floor_end" > "$d/status.txt"
        python3 "$ROOT/studies/lammps/repose_angle.py" "$d/final.dump" "$d/status.txt" "$d/angle.json"
        python3 "$PEERS/rolling_peers.py" result "$d" $code "$mu" "$eta" "$p" "$(cat "$dp/seed")" > "$d/result.tmp" && mv "$d/result.tmp" "$d/result.json"
        cat "$d/result.json"
      done
    done
  done
done

# ---- uq with the peers' single friction coefficient, the same cells ----
if [ $peer_friction = 1 ]; then
  # The static coefficients of the run (the study's) are the fill's as well in this scene.
  one_mu=$(python3 -c "
import sys, tomllib
s = tomllib.load(open(sys.argv[1], 'rb'))
print(' '.join(f'--set {k}.dynamic_friction_deg={s[k][\"static_friction_deg\"]} --set fill.{k}.dynamic_friction_deg={s[k][\"static_friction_deg\"]}' for k in ('pp', 'pw')))" "$out/scene.toml")
  for p in $(seq 1 "$nplace"); do
    dp=$(placement "$p")
    for mu in $mus; do
      for eta in $etas; do
        for code in $codes; do
          law=sds; [ $code = liggghts ] && law=epsd
          d=$out/runs/uq1mu-$law-mu$mu-eta$eta-p$p
          [ -f "$d/result.json" ] && continue
          [ $runs = 1 ] || continue
          mkdir -p "$d"
          echo "$cmdline" > "$d/cmd"
          echo "$(date -u +%H:%M:%S) uq $law with one friction coefficient, mu_r $mu eta_r $eta placement $p ..."
          # shellcheck disable=SC2086
          /usr/bin/time -f "%U %S %e" -o "$d/time" nice -n 10 "$UQ" sim "$SCENE" --seed "$(cat "$dp/seed")" --json "${sets[@]}" "${qsets[@]}" \
            --set pp.rolling_friction=$mu --set pp.rolling_damping=$eta --set pp.rolling_law=$law $one_mu > "$d/result.tmp"
          mv "$d/result.tmp" "$d/result.json"
        done
      done
    done
  done
fi

# ---- 3. the table and the summary ----
python3 "$PEERS/rolling_peers.py" table "$UQ" "$out" "$epsd_dir" "$uq_sds" | tee "$out/runs.txt"
{
  echo "command: $cmdline"
  echo "runs made by: $(cat "$out"/runs/*/cmd 2> /dev/null | sort -u | paste -sd ';' - | sed 's/;/; /g')"
  echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "machine: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) vCPU (shared; the peers ran one at a time under nice -n 10)"
  echo "peers: $(lmp -h | sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' | head -1 | sed 's/^/LAMMPS /'); $(dpkg-query -W -f='LIGGGHTS ${Version}' liggghts 2>/dev/null || echo LIGGGHTS)"
  echo "uq: $(git -C "$ROOT" rev-parse --short HEAD 2> /dev/null || echo "?") ($UQ); dt = $dt s"
  [ $quick = 1 ] && echo "QUICK: 100 spheres, a few thousand steps: the scene's figures mean nothing"
  echo
  if [ -f "$out/placement-check.txt" ]; then
    echo "== the placements (placement-check.txt) =="
    cat "$out/placement-check.txt"
    echo
  fi
  echo "== one contact (one-contact/one-contact.tsv) =="
  cat "$out/one-contact.txt"
  if [ -f "$out/one-contact-fine.txt" ]; then
    echo
    echo "== one contact at a tenth of the step (one-contact-fine/one-contact.tsv) =="
    cat "$out/one-contact-fine.txt"
  fi
  echo
  echo "== the scene (runs.tsv) =="
  cat "$out/runs.txt"
} > "$out/summary.txt"
echo "compare-rolling: $out/summary.txt"
[ $failed = 0 ] || { echo "compare-rolling: a peer run failed (above); rerun the command for its cell" >&2; exit 1; }
