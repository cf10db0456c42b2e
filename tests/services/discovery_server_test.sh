#!/usr/bin/env bash
# Discovery through a Fast DDS Discovery Server (the `fastdds discovery`
# tool of Debian's fastdds-tools) instead of multicast: plant, CPSS and
# controller as three processes with the multi-host participant profile (no
# --local), each told the server by Fast DDS's standard variable
# ROS_DISCOVERY_SERVER, in a network namespace of the test's own (only its
# loopback exists). The trace must be byte-identical to the in-process
# reference; and with the variable set but no server running, the services
# must not find each other (so the first run did go through the server).
# Needs root (for the namespace) and fastdds: exit 77 (skipped) otherwise.
set -euo pipefail
STABNET=$1
SCENARIO=$2
if [ "$(id -u)" -ne 0 ] || ! command -v fastdds > /dev/null || ! command -v unshare > /dev/null; then
  echo "needs root, fastdds (fastdds-tools) and unshare: skipped"
  exit 77
fi
if [ "${STABNET_IN_NETNS:-}" != 1 ]; then
  exec env STABNET_IN_NETNS=1 unshare --net --mount "$0" "$@"
fi
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
ip link set lo up
DOMAIN=56
name=$(basename "$SCENARIO" .yaml)
export ROS_DISCOVERY_SERVER=127.0.0.1:11811

timeout 60 "$STABNET" run "$SCENARIO" --mode direct --out "$WORK/direct" > /dev/null

run_three() {  # tag, run timeout (s)
  timeout 60 "$STABNET" plant --once --domain $DOMAIN --partition "ds-$1-$$" --id ds-plant > "$WORK/plant-$1.log" 2>&1 &
  pids+=($!)
  timeout 60 "$STABNET" stabilizer --kind cpss --once --domain $DOMAIN --partition "ds-$1-$$" --id ds-cpss > "$WORK/stabilizer-$1.log" 2>&1 &
  pids+=($!)
  set +e
  timeout "$2" "$STABNET" run "$SCENARIO" --mode external --domain $DOMAIN --partition "ds-$1-$$" --out "$WORK/$1" > "$WORK/run-$1.log" 2>&1
  rc=$?
  set -e
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  pids=()
}

# With the server.
timeout 120 fastdds discovery -i 0 -l 127.0.0.1 -p 11811 > "$WORK/server.log" 2>&1 &
server=$!
pids+=($server)
for _ in $(seq 100); do grep -q "Server is running" "$WORK/server.log" 2>/dev/null && break; sleep 0.1; done
grep -q "Server is running" "$WORK/server.log" || { echo "the discovery server did not start"; cat "$WORK/server.log"; exit 1; }
run_three server 60
[ "$rc" -eq 0 ] || { echo "through the discovery server: the run failed (exit code $rc)"; exit 1; }
cmp "$WORK/server/$name.csv" "$WORK/direct/$name.csv"
echo "through the discovery server: trace byte-identical to the in-process reference ($(wc -l < "$WORK/direct/$name.csv") rows)"
kill $server 2>/dev/null || true
wait $server 2>/dev/null || true

# Without it: nobody is found (the controller gives up after its 15 s).
run_three noserver 40
[ "$rc" -ne 0 ] || { echo "without the server the run still found its services: the variable was not used"; exit 1; }
grep -q "no idle plant found" "$WORK/run-noserver.log" || { echo "without the server: unexpected error"; cat "$WORK/run-noserver.log"; exit 1; }
echo "without the server (ROS_DISCOVERY_SERVER still set): $(grep -m1 -o 'no idle plant found[^;]*' "$WORK/run-noserver.log")"
