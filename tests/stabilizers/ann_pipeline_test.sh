#!/usr/bin/env bash
# The neural PSS from the command line, each step on its own: identification
# run -> identifier training (LM) -> controller training (closed loop) ->
# `stabnet stabilizer --kind ann --model DIR` as its own process serving a
# plant process, bit-identical to the in-process run. Then bad models and
# bad records fail with a reason. DDS: shared memory and 127.0.0.1 only.
set -euo pipefail
STABNET=$1
SRC=$2
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
PARTITION="ann-test-$$"
DOMAIN=24

timeout 60 "$STABNET" identify "$SRC/scenarios/kharrazi2015_identification.yaml" --out "$WORK/id.csv" > "$WORK/identify.log"
timeout 60 "$STABNET" train-identifier --data "$WORK/id.csv" --out "$WORK/model/identifier.json" --max-epochs 40 --quiet \
  --validate "$SRC/scenarios/cosim_cpss_a.yaml" > "$WORK/train_id.log"
grep -q "one-step NRMSE" "$WORK/train_id.log"
timeout 120 "$STABNET" train-controller --identifier "$WORK/model/identifier.json" --scenario "$SRC/scenarios/cosim_cpss_a.yaml" \
  --episodes 1 --out "$WORK/model" > "$WORK/train_nc.log"
test -s "$WORK/model/controller.json" && test -s "$WORK/model/controller_training.csv"

# The ann run scenario, pointing at this model.
sed -e "s|model: ../out/model|model: $WORK/model|" "$SRC/scenarios/cosim_ann_a.yaml" > "$WORK/cosim_ann_a.yaml"
timeout 60 "$STABNET" plant --once --local --domain $DOMAIN --partition "$PARTITION" --id ann-plant > "$WORK/plant.log" 2>&1 &
pids+=($!)
timeout 60 "$STABNET" stabilizer --kind ann --model "$WORK/model" --once --local --domain $DOMAIN --partition "$PARTITION" \
  --id ann-stabilizer > "$WORK/stabilizer.log" 2>&1 &
pids+=($!)
timeout 60 "$STABNET" run "$WORK/cosim_ann_a.yaml" --mode external --local --domain $DOMAIN --partition "$PARTITION" --out "$WORK/external" > "$WORK/external.log"
timeout 60 "$STABNET" run "$WORK/cosim_ann_a.yaml" --mode direct --out "$WORK/direct" > "$WORK/direct.log"
cmp "$WORK/external/cosim_ann_a.csv" "$WORK/direct/cosim_ann_a.csv"
echo "neural PSS in its own process: trajectory identical to the in-process run ($(wc -l < "$WORK/direct/cosim_ann_a.csv") rows)"
pids=()

# A corrupt model: the service refuses to start and says which file and field.
mkdir "$WORK/bad"
cp "$WORK/model/identifier.json" "$WORK/bad/"
sed -e 's/"hidden_neurons": 10/"hidden_neurons": 11/' "$WORK/model/controller.json" > "$WORK/bad/controller.json"
set +e
timeout 20 "$STABNET" stabilizer --kind ann --model "$WORK/bad" --once --local --domain $DOMAIN --partition "$PARTITION-bad" > "$WORK/bad.log" 2>&1
rc=$?
set -e
if [ $rc -eq 0 ] || ! grep -q "controller.json: network.layers" "$WORK/bad.log"; then echo "corrupt model accepted (rc $rc)"; cat "$WORK/bad.log"; exit 1; fi
echo "corrupt model refused: $(cat "$WORK/bad.log")"

# A bad record: the line and the column are named.
{ echo "time,upss,omega"; for i in $(seq 0 20); do echo "0.$(printf %02d $i),0,1"; done; echo "0.21,x,1"; } > "$WORK/bad.csv"
set +e
"$STABNET" train-identifier --data "$WORK/bad.csv" --out "$WORK/x.json" > "$WORK/badcsv.log" 2>&1
rc=$?
set -e
if [ $rc -eq 0 ] || ! grep -q "bad.csv:23: column 'upss'" "$WORK/badcsv.log"; then echo "bad record accepted (rc $rc)"; cat "$WORK/badcsv.log"; exit 1; fi
echo "bad record refused: $(cat "$WORK/badcsv.log")"
