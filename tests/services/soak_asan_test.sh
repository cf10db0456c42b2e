#!/usr/bin/env bash
# A long lockstep under AddressSanitizer and LeakSanitizer: a plant process,
# a CPSS process and a controller (`stabnet run --mode external`), each the
# ASan+UBSan build of stabnet, on this host (--local), for STEPS exchange
# steps (default 1,000,000: scenarios/cosim_cpss_a.yaml lengthened to
# STEPS x 10 ms). Prints each process's resident memory (VmRSS) a few
# seconds in and at the end of the run, and fails if LeakSanitizer or
# AddressSanitizer reports anything, a process fails, the trace has not
# STEPS + 1 rows, or a process's VmRSS grew by more than 8 MB from 5 s in to
# the end (measured: 1.8 MB for the plant, 0.4 MB for the controller, 0 for
# the CPSS over a million steps; 8 MB is 8 bytes a step). `make test` runs
# it after the unit tests under ASan (88 s here); docs/PERFORMANCE.md has
# the figures.
#   tests/services/soak_asan_test.sh ASAN_STABNET [STEPS]
# (the binary of `make build-asan`: build-asan/stabnet)
set -euo pipefail
STABNET=$1
STEPS=${2:-1000000}
SRC=$(cd "$(dirname "$0")/../.." && pwd)
if ! ldd "$STABNET" | grep -q libasan; then
  echo "$STABNET is not an AddressSanitizer build (no libasan): cmake --build build-asan --target stabnet"
  exit 2
fi
source "$SRC/tests/processes.sh"  # WORK, pids, the exit trap
# new_delete_type_mismatch=0: Debian's Fast DDS 2.9 deletes each DataReader's
# StatisticsReaderImpl (64 bytes) through ~RTPSReader with the base's size (56)
# when a reader is deleted (ASan's report: RTPSReader::~RTPSReader <-
# RTPSParticipantImpl::deleteUserEndpoint <- DataReaderImpl::stop, allocated in
# StatisticsReaderImpl::StatisticsReaderImpl; every frame inside
# libfastrtps.so.2.9). It is the library's, at the end of every DDS process;
# every other report still fails the soak.
# quarantine_size_mb=0: ASan holds freed blocks back (256 MB by default) to
# catch a use of them, and with it each service's VmRSS grew 150 -> 580 MB
# over the million steps, which says nothing of stabnet's memory; the unit
# tests under ASan keep the quarantine. SOAK_ASAN_EXTRA adds options (a later
# one wins: quarantine_size_mb=256 turns it back on, and the RSS check off).
QUARANTINE=quarantine_size_mb=0
case ${SOAK_ASAN_EXTRA:-} in *quarantine_size_mb=*) QUARANTINE_SET_BY_USER=1 ;; esac
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:exitcode=23:new_delete_type_mismatch=0:$QUARANTINE${SOAK_ASAN_EXTRA:+:$SOAK_ASAN_EXTRA}
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
DOMAIN=71
PARTITION="soak-$$-$RANDOM"
DDS=(--local --domain $DOMAIN --partition "$PARTITION")
T_END=$(python3 -c "print($STEPS * 0.01)")
sed -e "s/^simulation: .*/simulation: {t_end: $T_END, output_step: 0.01}/" -e 's/^name: .*/name: soak/' \
  "$SRC/scenarios/cosim_cpss_a.yaml" > "$WORK/soak.yaml"
grep -q "t_end: $T_END" "$WORK/soak.yaml" || { echo "could not lengthen the scenario"; exit 1; }

timeout 7200 "$STABNET" plant --once "${DDS[@]}" --id soak-plant > "$WORK/plant.log" 2>&1 &
plant=$!
pids+=($plant)
timeout 7200 "$STABNET" stabilizer --kind cpss --once "${DDS[@]}" --id soak-cpss > "$WORK/stabilizer.log" 2>&1 &
stab=$!
pids+=($stab)
start=$(date +%s)
timeout 7200 "$STABNET" run "$WORK/soak.yaml" --mode external "${DDS[@]}" --out "$WORK/out" > "$WORK/run.log" 2>&1 &
run=$!
pids+=($run)
# timeout's child is the process to measure.
child() { pgrep -P "$1" | head -1 || true; }
rss() { awk '/VmRSS/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }
sleep 5
declare -A first last
for name in plant stab run; do
  p=$(child "${!name}")
  first[$name]=$(rss "$p")
done
# Sample until the controller ends (the last sample is the end of the run).
while kill -0 $run 2>/dev/null; do
  for name in plant stab run; do
    p=$(child "${!name}")
    [ -n "$p" ] && v=$(rss "$p") && [ "$v" != 0 ] && last[$name]=$v
  done
  sleep 2
done
rc=0
wait $run || rc=$?
wait $plant || rc=$((rc ? rc : $?))
wait $stab || rc=$((rc ? rc : $?))
pids=()
wall=$(($(date +%s) - start))
for f in plant stabilizer run; do
  if grep -q "ERROR: \(AddressSanitizer\|LeakSanitizer\)\|runtime error:" "$WORK/$f.log"; then
    echo "== $f.log"; grep -A30 "ERROR: \|runtime error:" "$WORK/$f.log" | head -60; exit 1
  fi
done
[ $rc -eq 0 ] || { echo "a process failed (exit code $rc)"; tail -20 "$WORK/run.log"; exit 1; }
rows=$(($(wc -l < "$WORK/out/soak.csv") - 1))
[ "$rows" -eq $((STEPS + 1)) ] || { echo "the trace has $rows rows, not $((STEPS + 1))"; exit 1; }
echo "soak: $STEPS lockstep steps under ASan+LSan+UBSan in $wall s, no sanitizer report, $rows trace rows"
grew=0
for name in plant stab run; do
  echo "  $name: VmRSS ${first[$name]:-?} kB 5 s in, ${last[$name]:-?} kB at the end"
  if [ -z "${first[$name]:-}" ] || [ -z "${last[$name]:-}" ] || [ "${first[$name]}" = 0 ]; then
    echo "  $name: its VmRSS was not read"
    grew=1
  elif [ -z "${QUARANTINE_SET_BY_USER:-}" ] && [ $((last[$name] - first[$name])) -gt 8192 ]; then
    echo "  $name: grew by $((last[$name] - first[$name])) kB, more than 8192"
    grew=1
  fi
done
[ $grew -eq 0 ]
