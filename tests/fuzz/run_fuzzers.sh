#!/usr/bin/env bash
# Runs the libFuzzer targets of fuzz/ for a bounded time each, on a seed
# corpus of what stabnet ships and writes, and fails on the first crash, hang,
# leak, sanitizer report or unclear error (fuzz/fuzz_oracle.h). Part of
# `make test` (and `make fuzz`).
#
#   tests/fuzz/run_fuzzers.sh FUZZ_BUILD STABNET SOURCE [SECONDS]
#
# FUZZ_BUILD/fuzz holds stabnet_fuzz_{scenario,model,dataset_csv}; STABNET is the
# normal program, which writes the seed model files and record; SECONDS per
# target (default 40); FUZZ_SEED (default 1) fixes libFuzzer's random seed,
# so a run is repeatable up to how many inputs fit in the time. An input that fails is kept in out/fuzz/ (the
# reproducer: FUZZ_BUILD/fuzz/stabnet_fuzz_TARGET out/fuzz/TARGET-crash-...).
set -euo pipefail
FUZZ_BUILD=$1
STABNET=$2
SRC=$3
SECONDS_EACH=${4:-40}
WORK=$(mktemp -d /tmp/stabnet_fuzz.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
KEEP="$SRC/out/fuzz"
mkdir -p "$KEEP"

# Seeds. Scenarios: every shipped scenario and experiment file.
mkdir -p "$WORK/scenario" "$WORK/model" "$WORK/dataset_csv"
cp "$SRC"/scenarios/*.yaml "$WORK/scenario/"
# Model files: an identifier and a controller trained by the program (a few
# epochs: the format, not the fit, is what is fuzzed), without their training
# records (long, and not read by the loaders).
timeout 120 "$STABNET" identify "$SRC/scenarios/kharrazi2015_identification.yaml" --out "$WORK/id.csv" > /dev/null
timeout 120 "$STABNET" train-identifier --data "$WORK/id.csv" --out "$WORK/m/identifier.json" --max-epochs 5 --quiet > /dev/null
timeout 300 "$STABNET" train-controller --identifier "$WORK/m/identifier.json" --scenario "$SRC/scenarios/cosim_cpss_a.yaml" \
  --episodes 1 --out "$WORK/m" > /dev/null
python3 - "$WORK/m" "$WORK/model" <<'PY'
import json, os, sys
for name in ("identifier.json", "controller.json"):
    m = json.load(open(os.path.join(sys.argv[1], name)))
    m.pop("training", None)
    json.dump(m, open(os.path.join(sys.argv[2], name), "w"), indent=1)
PY
# Records: the first rows of the program's own, and the same as other tools
# export them (semicolons, tabs, units in the header, comments, extra columns).
head -n 40 "$WORK/id.csv" > "$WORK/dataset_csv/stabnet.csv"
{ echo "# exported"; echo "Time [s];Vs [pu];Speed [pu];Pe [pu]"; tail -n +2 "$WORK/dataset_csv/stabnet.csv" | awk -F, '{print $1";"$2";"$3";0.9"}'; } \
  > "$WORK/dataset_csv/semicolons.csv"
tail -n +2 "$WORK/dataset_csv/stabnet.csv" | awk -F, 'BEGIN{print "t\tu\tw\tvt"}{print $1"\t"$2"\t"$3"\t1.0"}' > "$WORK/dataset_csv/tabs.csv"

# Inputs that once broke a loader (tests/fuzz/regressions/): replayed first,
# each must now pass, and then seeds of the run.
REGRESSIONS="$SRC/tests/fuzz/regressions"
status=0
for target in scenario model dataset_csv; do
  mapfile -t kept < <(find "$REGRESSIONS/$target" -type f ! -name '.*' 2>/dev/null | sort)
  if [ ${#kept[@]} -gt 0 ]; then
    if ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
       timeout 300 "$FUZZ_BUILD/fuzz/stabnet_fuzz_$target" -runs=1 "${kept[@]}" > "$WORK/$target.replay.log" 2>&1; then
      echo "fuzz $target: ${#kept[@]} kept regression inputs replayed, all refused cleanly or loaded"
    else
      status=1
      echo "fuzz $target: a kept regression input FAILS again (tests/fuzz/regressions/$target)"
      grep -E "fuzz finding|ERROR: |SUMMARY: |runtime error|Running: " "$WORK/$target.replay.log" | head -n 20 || true
    fi
    cp "${kept[@]}" "$WORK/$target/"
  fi
done
for target in scenario model dataset_csv; do
  case $target in
    scenario) max_len=16384 ;;
    model) max_len=16384 ;;
    dataset_csv) max_len=4096 ;;
  esac
  log="$WORK/$target.log"
  # -timeout: one input taking 10 s is a hang; -rss_limit_mb: a leak or a
  # huge allocation is a finding too. The run stops by itself after
  # SECONDS_EACH (and libFuzzer's own bound on inputs is not needed).
  if ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
     timeout $((SECONDS_EACH + 120)) "$FUZZ_BUILD/fuzz/stabnet_fuzz_$target" "$WORK/$target" \
       -seed="${FUZZ_SEED:-1}" -max_total_time="$SECONDS_EACH" -max_len=$max_len -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$KEEP/$target-" > "$log" 2>&1; then
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 || true)
    echo "fuzz $target: $execs inputs in ${SECONDS_EACH} s, no finding (${cov:-cov: ?} edges, corpus $(ls "$WORK/$target" | wc -l) files)"
  else
    status=1
    echo "fuzz $target: FINDING (input kept under $KEEP/$target-*)"
    grep -E "fuzz finding|ERROR: |SUMMARY: |runtime error" "$log" | head -n 20 || tail -n 30 "$log"
  fi
done
exit $status
