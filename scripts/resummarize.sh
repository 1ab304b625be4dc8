#!/usr/bin/env bash
# Remakes the summary of every committed results folder (or of the folders named) with the
# options it was made with (bootstrap resamples, --surrogate), after a change to what a summary
# holds; tests/summary_regenerate.rs then checks the committed summaries against their rows.
# Comparison folders (`uq summarize A --compare B`) are not remade here. Run from the
# repository root: a study's `u_num = { from = [...] }` paths are relative to it.
#
#   scripts/resummarize.sh                       # every folder of results/ with a summary
#   scripts/resummarize.sh results/apparatus/width
set -euo pipefail
cd "$(dirname "$0")/.."
uq=${UQ:-target/debug/uq}
[ -x "$uq" ] || cargo build --locked --bin uq
if [ $# -gt 0 ]; then
  folders=("$@")
else
  mapfile -t folders < <(find results -name plan.parquet -printf '%h\n' | sort)
fi
for dir in "${folders[@]}"; do
  json="$dir/summary/summary.json"
  [ -f "$json" ] || { echo "skip $dir: no summary"; continue; }
  read -r resamples surrogate < <(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print(j["bootstrap"]["resamples"], "yes" if j.get("surrogate_requested") else "no")' "$json")
  args=(summarize "$dir" --bootstrap "$resamples")
  [ "$surrogate" = yes ] && args+=(--surrogate)
  echo "$uq ${args[*]}"
  "$uq" "${args[@]}" > /dev/null
done
