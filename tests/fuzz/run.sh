#!/usr/bin/env bash
# Run every cargo-fuzz target of the project for RUNS executions each (default 20000: the CI
# smoke). Needs nightly Rust and cargo-fuzz (`tools/ensure-deps.sh fuzz`). Prints one line per
# target with the executions done, and fails on the first crash or timeout.
#
#   tests/fuzz/run.sh            # smoke (make fuzz-smoke, part of make test)
#   RUNS=10000000 tests/fuzz/run.sh   # the long runs (make fuzz)
set -euo pipefail
cd "$(dirname "$0")/../.."
RUNS="${RUNS:-20000}"
run() { # dir target max_len
  local dir=$1 target=$2 max_len=$3
  mkdir -p "$dir/fuzz/work/$target" "$dir/fuzz/corpus/$target"
  local log
  log=$(mktemp)
  if ! (cd "$dir" && cargo +nightly fuzz run -a "$target" "fuzz/work/$target" "fuzz/corpus/$target" -- \
        -runs="$RUNS" -max_len="$max_len" -timeout=10 >"$log" 2>&1); then
    tail -40 "$log"
    echo "fuzz $target: FAILED"
    exit 1
  fi
  echo "fuzz $target: $(grep -Eo 'Done [0-9]+ runs in [0-9]+ second\(s\)' "$log" | tail -1)"
  rm -f "$log"
}
run shared-proto/rust client_msg 1400
run shared-proto/rust server_msg 1400
run shared-proto/rust roundtrip 1400
run shared-proto/rust session 4096
run shared-proto/rust frames 8192
run server/kappa-sim parse 65536
