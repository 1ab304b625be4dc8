#!/usr/bin/env bash
# uq's statistics against independent implementations, on the same data, into results/crosscheck/:
#   saltelli-salib.txt  Saltelli S1 and Jansen ST against SALib's, on the rows of
#                       studies/crosscheck-saltelli.toml (an offset linear model with per-run noise)
#   gp-sklearn.txt      the Gaussian-process fits of committed surrogates against scikit-learn's
#   pbox-scipy.txt      the p-box section of the committed nested study against numpy and scipy
# Needs python3 with pyarrow, SALib and scikit-learn (`pip install pyarrow SALib scikit-learn`).
#
#   scripts/crosscheck/run.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
uq=${UQ:-target/debug/uq}
[ -x "$uq" ] || cargo build --locked --bin uq
out=results/crosscheck
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$uq" study studies/crosscheck-saltelli.toml --out "$tmp/saltelli" > /dev/null 2>&1
versions() { python3 -c "import importlib.metadata as m, sys; print(', '.join(f'{p} {m.version(p)}' for p in sys.argv[1:]))" "$@"; }
{
  echo "# scripts/crosscheck/run.sh on $(lscpu | sed -n 's/^Model name: *//p'), $(date -u +%F); $(versions SALib numpy)"
  echo "# exact for the noisy output: S1 = 0.1667 and ST = 0.6667 for each input"
  python3 scripts/crosscheck/saltelli_salib.py "$tmp/saltelli" | sed "s|$tmp/saltelli|studies/crosscheck-saltelli.toml|"
} > "$out/saltelli-salib.tmp" && mv "$out/saltelli-salib.tmp" "$out/saltelli-salib.txt"
{
  echo "# scripts/crosscheck/run.sh on $(lscpu | sed -n 's/^Model name: *//p'), $(date -u +%F); $(versions scikit-learn numpy)"
  python3 scripts/crosscheck/gp_sklearn.py results/table2/parameters/summary/surrogate-angle_deg.json \
    results/table2/nested-quick/summary/surrogate-angle_deg.json results/apparatus/lhs/summary/surrogate-angle_deg.json \
    results/rolling-calibration/summary/surrogate-angle_deg.json
} > "$out/gp-sklearn.tmp" && mv "$out/gp-sklearn.tmp" "$out/gp-sklearn.txt"
{
  echo "# scripts/crosscheck/run.sh on $(lscpu | sed -n 's/^Model name: *//p'), $(date -u +%F); $(versions scipy numpy)"
  python3 scripts/crosscheck/pbox_scipy.py results/table2/nested
} > "$out/pbox-scipy.tmp" && mv "$out/pbox-scipy.tmp" "$out/pbox-scipy.txt"
cat "$out/saltelli-salib.txt" "$out/gp-sklearn.txt" "$out/pbox-scipy.txt"
