#!/usr/bin/env bash
# The full kill soak of tests/runner_soak.rs (200 SIGKILLs of two workers, then one resume),
# with its result written to results/soak/last.txt beside the machine and the command.
#   scripts/soak.sh [KILLS]
set -euo pipefail
cd "$(dirname "$0")/.."
kills=${1:-200}
out=results/soak/last.txt
mkdir -p results/soak
log=$(mktemp)
trap 'rm -f "$log"' EXIT
UQ_SOAK_KILLS=$kills cargo test --locked --test runner_soak -- --nocapture >"$log" 2>&1 || { cat "$log"; exit 1; }
tmp=$(mktemp results/soak/.last.txt.XXXX)
{
  echo "command: UQ_SOAK_KILLS=$kills cargo test --locked --test runner_soak -- --nocapture (scripts/soak.sh $kills)"
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "machine: $(nproc) vCPU, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(free -g | awk '/Mem:/ {print $2}') GiB"
  echo "code: $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- src tests || echo ' (with uncommitted changes)')"
  grep -E '^soak:|^test result' "$log"
} >"$tmp"
mv "$tmp" "$out"
cat "$out"
