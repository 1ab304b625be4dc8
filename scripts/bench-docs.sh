#!/usr/bin/env bash
# The benchmarks whose figures the docs quote, each into its own file of results/bench/ with the
# command, the machine and the date on its first line:
#   stats-costs.txt  cargo bench -p uq-stats --bench costs     (docs/statistics.md, "Measured costs")
#   stats-gp.txt     cargo bench -p uq-stats --bench gp        (the same section, the surrogate)
#   summarize.txt    cargo bench --profile dev --bench summarize (docs/summaries.md, "Benchmark")
#   levels.txt       cargo bench --profile dev --bench levels  (docs/summaries.md, "Cost of the analysis")
#   runner.txt       uq plan / run / summarize on studies/noop-bench.toml, the Ishigami study and
#                    studies/quick.toml, wall and CPU seconds and peak RSS (docs/studies.md, "Benchmarks")
# Run it on an otherwise idle machine; the release build of uq-stats takes a few minutes the
# first time.
#
#   scripts/bench-docs.sh [NAME...]     # default: all five
set -euo pipefail
cd "$(dirname "$0")/.."
out=results/bench
mkdir -p "$out"
uq=${UQ:-target/debug/uq}
machine="$(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) vCPU"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
record() {  # NAME COMMAND...: runs the command, its stdout into $out/NAME.txt under a header
  local name=$1; shift
  { echo "# $* ; $machine ; $(date -u +%F)"; "$@"; } > "$tmp/$name.txt"
  mv "$tmp/$name.txt" "$out/$name.txt"
  echo "$out/$name.txt"
}
timed() {  # LABEL COMMAND...: one line, label, wall s, CPU s (user + sys), peak RSS in MB
  local label=$1; shift
  /usr/bin/time -f "%e %U %S %M" -o "$tmp/t" "$@" > /dev/null 2>&1
  read -r e u s m < "$tmp/t"
  printf '%-58s wall %7.2f s  CPU %7.2f s  peak RSS %5.0f MB\n' "$label" "$e" "$(echo "$u + $s" | bc)" "$(echo "$m / 1024" | bc)"
}
runner() {
  [ -x "$uq" ] || cargo build --locked --bin uq > /dev/null 2>&1
  for i in 1 2 3; do
    rm -rf "$tmp/noop"
    timed "uq plan studies/noop-bench.toml (10^5 runs), try $i" "$uq" plan studies/noop-bench.toml --out "$tmp/noop"
  done
  timed "uq run, 10^5 noop runs, --jobs 1" "$uq" run "$tmp/noop" --jobs 1
  timed "uq run again, nothing left to do" "$uq" run "$tmp/noop" --jobs 1
  rm -rf "$tmp/noop"; "$uq" plan studies/noop-bench.toml --out "$tmp/noop" > /dev/null
  timed "uq run, 10^5 noop runs, --jobs 2" "$uq" run "$tmp/noop" --jobs 2
  sed -e 's/^n = 100000/n = 10000/' studies/noop-bench.toml > "$tmp/noop1.toml"
  grep -q '^claim_chunk' "$tmp/noop1.toml" && sed -i 's/^claim_chunk.*/claim_chunk = 1/' "$tmp/noop1.toml" || sed -i '0,/^seed/s//claim_chunk = 1\nseed/' "$tmp/noop1.toml"
  "$uq" plan "$tmp/noop1.toml" --out "$tmp/noop1" > /dev/null
  timed "uq run, 10^4 noop runs, claim_chunk = 1, --jobs 1" "$uq" run "$tmp/noop1" --jobs 1
  timed "uq plan studies/ishigami.toml" "$uq" plan studies/ishigami.toml --out "$tmp/ish"
  timed "uq run, the Ishigami study" "$uq" run "$tmp/ish"
  timed "uq summarize, the Ishigami study" "$uq" summarize "$tmp/ish"
  "$uq" plan studies/quick.toml --out "$tmp/quick" > /dev/null
  timed "uq run, studies/quick.toml (10 reduced runs), --jobs 2" "$uq" run "$tmp/quick" --jobs 2
  timed "uq summarize, studies/quick.toml" "$uq" summarize "$tmp/quick"
}
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(stats-costs stats-gp summarize levels runner)
for n in "${names[@]}"; do
  case $n in
    stats-costs) record stats-costs cargo bench --locked -q -p uq-stats --bench costs ;;
    stats-gp) record stats-gp cargo bench --locked -q -p uq-stats --bench gp ;;
    summarize) record summarize cargo bench --locked -q --profile dev --bench summarize ;;
    levels) record levels cargo bench --locked -q --profile dev --bench levels ;;
    runner) record runner runner ;;
    *) echo "bench-docs.sh: unknown benchmark $n (allowed: stats-costs, stats-gp, summarize, levels, runner)" >&2; exit 2 ;;
  esac
done
