#!/usr/bin/env bash
# The other side gone: stabnet's CPSS service is killed (SIGKILL) in the
# middle of a run whose plant is a Python program on the C API; the plant's
# next exchange comes back empty within its timeout, naming the step and the
# stabilizer; the controller (stabnet run --mode external) ends with an
# error naming the stabilizer. This host only; every process under `timeout`.
set -euo pipefail
STABNET=$1
LIBRARY=$2
SCENARIO=$3
PYDIR=$4
DOMAIN=$5
TEST_DIR=$(dirname "$0")
source "$TEST_DIR/../processes.sh"  # WORK, pids, the exit trap
export STABNET_CLIENT_LIBRARY="$LIBRARY" PYTHONPATH="$PYDIR"
PARTITION="capi-gone-$$"
mkdir -p "$WORK/flags"

timeout 60 "$STABNET" stabilizer --kind cpss --once --local --domain "$DOMAIN" --partition "$PARTITION" --id gone-cpss \
  > "$WORK/stabilizer.log" 2>&1 &
service=$!
pids+=($service)
timeout 60 python3 "$TEST_DIR/python_gone_test.py" "$DOMAIN" "$PARTITION" gone-plant gone-cpss "$WORK/flags" > "$WORK/plant.log" 2>&1 &
plant=$!
pids+=($plant)
timeout 60 "$STABNET" run "$SCENARIO" --mode external --local --domain "$DOMAIN" --partition "$PARTITION" --out "$WORK/run" \
  > "$WORK/run.log" 2>&1 &
controller=$!
pids+=($controller)
for _ in $(seq 1 300); do [ -f "$WORK/flags/kill" ] && break; sleep 0.1; done
[ -f "$WORK/flags/kill" ] || { echo "the plant never reached step 100"; exit 1; }
# `timeout` runs the service as its child: kill the service itself.
pkill -KILL -P "$service" || kill -KILL "$service"
touch "$WORK/flags/killed"
wait $plant  # its status is the test's (set -e)
wait $controller || true  # an aborted run may exit non-zero; what it says is checked below
grep -q "no answer within 1.0* s from .*gone-cpss" "$WORK/plant.log" || { cat "$WORK/plant.log"; exit 1; }
grep -q "^ok   a state at t = k h + 1 ms refused: .*not step x exchange step" "$WORK/plant.log" || { cat "$WORK/plant.log"; exit 1; }
grep "^ok   a state at t = k h" "$WORK/plant.log"
# The controller reports the plant's reason, and that the dead stabilizer's
# events never came (its heartbeat lease ran out: it does not wait 15 s for
# them and fail).
grep -q "^outcome    aborted: .*no answer within 1.0* s from gone-cpss" "$WORK/run.log" || { cat "$WORK/run.log"; exit 1; }
grep -q "none received: the process of gone-cpss was lost" "$WORK/run.log" || { cat "$WORK/run.log"; exit 1; }
echo "the other side gone: $(grep -o 'exchange of step.*' "$WORK/plant.log" | head -1); the controller: $(grep -m1 -o '^outcome.*' "$WORK/run.log")"
