#!/usr/bin/env bash
# Runs every fuzz target for SECONDS each (default 300) on nightly, from the bundled seeds,
# and prints each target's executions. No sanitizer (-s none): zmpath's unsafe code is a few
# libc calls (allocator tuning, thread priority) and the AVX2 loads of the stop margins from
# bounds-checked slices, and uninstrumented runs are ~10x faster. Crashes land in
# fuzz/artifacts/<target>/.
# Usage: fuzz/run.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:-300}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(scenario_yaml urdf ipc_request plan_json replan_request)
for t in "${targets[@]}"; do
  mkdir -p "corpus/$t"
  log="corpus/$t.log"
  cargo +nightly fuzz run -O -s none "$t" "corpus/$t" "seeds/$t" -- \
    -max_total_time="$seconds" -max_len=20000 -timeout=30 -rss_limit_mb=4096 \
    -print_final_stats=1 >"$log" 2>&1 || echo "$t: fuzzer stopped with an error (see fuzz/$log)"
  echo "$t: $(grep -E '^Done [0-9]+ runs' "$log" || tail -n 3 "$log")"
done
