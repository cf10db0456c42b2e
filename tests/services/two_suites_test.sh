#!/usr/bin/env bash
# Two test suites at once on one host (two CI jobs, two users; issue 14):
# two copies of the DDS test binary started together, then two copies of
# multiprocess_test.sh started together. Every copy must pass: each picks
# partitions of its own (its pid), so they never meet on DDS, and no test
# ends in std::terminate. Each copy is bounded by `timeout`; each copy's
# result is printed, and the tail of its log when it failed.
#
# Usage: two_suites_test.sh DDS_TEST_BINARY STABNET SCENARIO
set -uo pipefail
DDS_TESTS=$1
STABNET=$2
SCENARIO=$3
TEST_DIR=$(cd "$(dirname "$0")" && pwd)
source "$TEST_DIR/../processes.sh"  # WORK, pids, the exit trap

failed=0
# Starts the command twice at once (copies a and b), waits for both, says how each ended.
twice() {  # label limit_s command...
  local label=$1 limit=$2
  shift 2
  local start copy rc
  start=$(date +%s)
  for copy in a b; do
    timeout -k 5 "$limit" "$@" > "$WORK/$label-$copy.out" 2>&1 &
    pids+=($!)
  done
  for copy in a b; do
    wait "${pids[0]}"
    rc=$?
    pids=("${pids[@]:1}")
    local summary
    summary=$(grep -E '^\[  (PASSED|FAILED)  \] [0-9]+ test|^multi-process trajectory|^SIGTERM' "$WORK/$label-$copy.out" | tr '\n' ' ')
    if [ $rc -eq 0 ]; then
      echo "$label copy $copy: passed (exit 0) $summary"
    else
      failed=1
      case $rc in
        124|137) why="killed by timeout after ${limit} s" ;;
        134) why="aborted (SIGABRT: std::terminate?)" ;;
        *) why="exit $rc" ;;
      esac
      echo "$label copy $copy: FAILED, $why $summary"
      grep -E '^\[  FAILED  \]|terminate called|Failure|still running' "$WORK/$label-$copy.out" | head -40
      echo "== tail of $label copy $copy"
      tail -30 "$WORK/$label-$copy.out"
    fi
  done
  echo "$label: both copies ended within $(( $(date +%s) - start )) s"
}

twice stabnet_dds_tests 150 "$DDS_TESTS"
twice multiprocess_test.sh 120 "$TEST_DIR/multiprocess_test.sh" "$STABNET" "$SCENARIO"

if [ $failed -ne 0 ]; then
  echo "two test suites at once: FAILED"
  exit 1
fi
echo "two test suites at once: every copy passed"
