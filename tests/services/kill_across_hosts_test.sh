#!/usr/bin/env bash
# Across three hosts made of network namespaces (namespace_hosts.sh: the
# plant, the CPSS and the controller each on its own, default multicast
# discovery, the multi-host participant profile, no --local), as a new user
# would try it:
#   1. `stabnet run --mode external` of the shipped co-simulation gives the
#      trace of `--mode direct`, byte for byte;
#   2. the CPSS killed with SIGKILL mid-run (cosim.on_stabilizer_lost:
#      abort): the plant hears of it through the stabilizer's DDS heartbeat
#      (lease 100 ms) and ends the run; the record says after how many ms.
#      Printed, and checked against 1 s (a loaded CI machine stretches it;
#      the 10 s stabilizer timeout is what ended such a run before).
# Every process is bounded by `timeout`. Needs root: 77 (skipped) otherwise.
set -euo pipefail
STABNET=$1
SRC=$2
# shellcheck source=namespace_hosts.sh
source "$(dirname "$0")/namespace_hosts.sh"
make_hosts plant cpss ctl
DOMAIN=73
SCENARIO="$SRC/scenarios/cosim_cpss_a.yaml"

# --- 1. the same trace as in process ------------------------------------------
P="kh-$$-$RANDOM"
DDS=(--domain $DOMAIN --partition "$P")
timeout 120 "$STABNET" run "$SCENARIO" --mode direct --out "$WORK/direct" > /dev/null
on_bg plant "$WORK/plant.log" timeout 120 "$STABNET" plant --once "${DDS[@]}" --id kh-plant
on_bg cpss "$WORK/stabilizer.log" timeout 120 "$STABNET" stabilizer --kind cpss --once "${DDS[@]}" --id kh-cpss
start=$(date +%s%N)
on ctl timeout 120 "$STABNET" run "$SCENARIO" --mode external "${DDS[@]}" --out "$WORK/hosts" > "$WORK/run.log" 2>&1
wall_ms=$((($(date +%s%N) - start) / 1000000))
cmp "$WORK/hosts/cosim_cpss_a.csv" "$WORK/direct/cosim_cpss_a.csv"
echo "stabnet run --mode external across three namespace hosts: trace byte-identical to --mode direct ($(wc -l < "$WORK/direct/cosim_cpss_a.csv") rows, ${wall_ms} ms with discovery)"
wait

# --- 2. the stabilizer killed mid-run -----------------------------------------
# Long enough (150,000 steps of 2 ms, several seconds across the bridge)
# for a kill 3 s after the start to land inside the run.
sed -e 's/^simulation: {t_end: 15, output_step: 0.01}/simulation: {t_end: 300, output_step: 0.01}/' \
    -e 's/^  exchange_step: 0.01 .*/  exchange_step: 0.002/' \
    -e 's/^cosim:/cosim:\n  on_stabilizer_lost: abort/' "$SCENARIO" > "$WORK/lost.yaml"
grep -q "t_end: 300" "$WORK/lost.yaml" && grep -q "exchange_step: 0.002" "$WORK/lost.yaml" ||
  { echo "could not derive the test scenario from $SCENARIO"; exit 1; }
P="kh-lost-$$-$RANDOM"
DDS=(--domain $DOMAIN --partition "$P")
on_bg plant "$WORK/lost-plant.log" timeout 120 "$STABNET" plant --once "${DDS[@]}" --id kh-plant
on_bg cpss "$WORK/lost-stabilizer.log" "$STABNET" stabilizer --kind cpss "${DDS[@]}" --id kh-cpss
victim=$BG_PID
on_bg ctl "$WORK/lost-run.log" timeout 120 "$STABNET" run "$WORK/lost.yaml" --mode external "${DDS[@]}" --out "$WORK/lost"
run=$BG_PID
sleep 3
kill -0 $run 2>/dev/null || { echo "the run ended before the kill (too fast for this test)"; cat "$WORK/lost-run.log"; exit 1; }
kill -KILL $victim
set +e
wait $run
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "stabnet run should report an aborted run (exit code 2), got $rc"; exit 1; }
reason=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["reason"])' "$WORK/lost/cosim_cpss_a_summary.json")
echo "reason: $reason"
echo "$reason" | grep -q "stabilizer 'kh-cpss' lost at step [0-9]* (t = [0-9.]* s): its DDS liveliness lease ran out [0-9]* ms after state" ||
  { echo "the reason does not say which stabilizer was lost, when, and how soon"; exit 1; }
detect_ms=$(echo "$reason" | sed -n 's/.*lease ran out \([0-9]*\) ms after.*/\1/p')
[ "$detect_ms" -le 1000 ] || { echo "detected ${detect_ms} ms after the last state (lease 100 ms)"; exit 1; }
echo "the CPSS killed across namespace hosts: lost detected ${detect_ms} ms after the last state was sent (lease 100 ms)"
