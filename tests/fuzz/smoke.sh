#!/usr/bin/env bash
# Bounded fuzz smoke suite: replays every seed (one test), then a fixed-length fuzz run from
# them (one test). Deterministic (-seed=1, fixed -runs), ~30 s. Last line: N passed, N failed.
set -uo pipefail
BUILD=${BUILD:-build}
fuzzer=$BUILD/fuzz/fuzz_ingest
seeds=$BUILD/fuzz/seeds
runs=${LXG_FUZZ_RUNS:-60000}
pass=0; fail=0
if [ ! -x "$fuzzer" ] || [ ! -d "$seeds" ]; then
  echo "fuzz-smoke: $fuzzer or $seeds missing (make fuzz-build)"; echo "0 passed, 1 failed"; exit 1
fi
n_seeds=$(find "$seeds" -type f ! -name .done | wc -l)
# Test 1: every seed runs clean (one process; -runs=0 only executes the given inputs).
if "$fuzzer" -runs=0 "$seeds" >/dev/null 2>&1 && [ "$n_seeds" -gt 0 ]; then
  pass=$((pass + 1)); echo "seed replay: $n_seeds seeds clean"
else
  fail=$((fail + 1)); echo "seed replay failed ($n_seeds seeds)"
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if "$fuzzer" -seed=1 -runs="$runs" -max_len=16384 -max_total_time=120 -print_final_stats=1 "$work" "$seeds" \
     >"$work/log" 2>&1; then
  pass=$((pass + 1))
  echo "fuzz run: $(grep -E 'stat::number_of_executed_units' "$work/log" | awk '{print $2}') executions clean"
else
  fail=$((fail + 1)); echo "fuzz run failed:"; tail -n 40 "$work/log"
fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
