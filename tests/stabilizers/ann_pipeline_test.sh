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
  --validate "$SRC/scenarios/cosim_cpss_a.yaml" --predictions "$WORK/predictions.csv" > "$WORK/train_id.log"
# The identifier's own test block: its one-step NRMSE is a finite number,
# well below 1 (the NRMSE of predicting the mean) and below persistence
# (w^(k+1) = w(k), the bar any one-step predictor must clear), and it was
# trained on every sample of the record.
python3 - "$WORK/model/identifier.json" "$WORK/id.csv" <<'PY'
import json, math, sys
t = json.load(open(sys.argv[1]))["training"]
e = t["one_step_test"]
nrmse, persistence = e["nrmse"], e["persistence_nrmse"]
rows = sum(1 for _ in open(sys.argv[2])) - 1
problems = []
if not (isinstance(nrmse, (int, float)) and math.isfinite(nrmse) and 0.0 < nrmse < 0.5):
    problems.append(f"one-step NRMSE {nrmse!r} is not a finite number in (0, 0.5)")
elif not nrmse < persistence:
    problems.append(f"one-step NRMSE {nrmse} does not beat persistence {persistence}")
if t["samples"] != rows:
    problems.append(f"trained on {t['samples']} samples, the record has {rows}")
if not 1 <= t["epochs"] <= 40:
    problems.append(f"{t['epochs']} epochs, asked at most 40")
if problems:
    sys.exit("identifier: " + "; ".join(problems))
print(f"identifier: one-step NRMSE {nrmse:.4g} < persistence {persistence:.4g}, {rows} samples")
PY
# --predictions (what bench/identifier_vs_sklearn.py compares another tool
# on): one row per sample of the record, the blocks 70/15/15 in time order,
# and the test block's one-step NRMSE computed from the file equal to the
# one the model file records.
python3 - "$WORK/predictions.csv" "$WORK/model/identifier.json" "$WORK/id.csv" <<'PY'
import csv, json, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
recorded = json.load(open(sys.argv[2]))["training"]["one_step_test"]["nrmse"]
n = sum(1 for _ in open(sys.argv[3])) - 1
blocks = [r["block"] for r in rows]
problems = []
if len(rows) != n:
    problems.append(f"{len(rows)} rows for {n} samples")
ntrain, nval = math.floor(0.7 * n), math.floor(0.15 * n)
expected = ["train"] * ntrain + ["validation"] * nval + ["test"] * (n - ntrain - nval)
if blocks != expected:
    problems.append("blocks are not train/validation/test 70/15/15 in time order")
if any(r["one_step_omega_pu"] for r in rows[:3]) or not all(r["one_step_omega_pu"] for r in rows[3:]):
    problems.append("a prediction is missing after the first n+1 = 3 samples, or present before")
test = [(float(r["omega_pu"]), float(r["one_step_omega_pu"])) for r in rows if r["block"] == "test"]
mean = sum(w for w, _ in test) / len(test)
computed = math.sqrt(sum((w - p) ** 2 for w, p in test) / sum((w - mean) ** 2 for w, _ in test))
if not abs(computed - recorded) <= 1e-9 * recorded:
    problems.append(f"test-block NRMSE from the file {computed!r}, the model file records {recorded!r}")
if problems:
    sys.exit("predictions: " + "; ".join(problems))
print(f"predictions: {len(rows)} rows, test-block one-step NRMSE {computed:.6g} as recorded")
PY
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
# The trained model loaded and acted: both runs stable, a row per 10 ms of
# the 15 s run (t_end / output_step + 1 = 1501, from the scenario), UPSS not
# all zero, within the controller's +-0.1 pu limit and the scenario's
# rate limit (5 pu/s: 0.05 pu per 10 ms step).
grep -q "^outcome    stable" "$WORK/direct.log" || { echo "direct run not stable"; cat "$WORK/direct.log"; exit 1; }
grep -q "^outcome    stable" "$WORK/external.log" || { echo "external run not stable"; cat "$WORK/external.log"; exit 1; }
python3 - "$WORK/direct/cosim_ann_a.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
u = [float(r["upss_pu"]) for r in rows]
problems = []
if len(rows) != 1501:
    problems.append(f"{len(rows)} rows, expected 1501")
if max(abs(x) for x in u) == 0.0:
    problems.append("UPSS is zero throughout: the neural PSS did not act")
if max(abs(x) for x in u) > 0.1 + 1e-12:
    problems.append(f"|UPSS| reaches {max(abs(x) for x in u)} > 0.1 pu")
steps = [abs(b - a) for a, b in zip(u, u[1:])]
if max(steps) > 0.05 + 1e-12:
    problems.append(f"UPSS steps by {max(steps)} pu in 10 ms, above the 5 pu/s rate limit")
if problems:
    sys.exit("neural PSS run: " + "; ".join(problems))
print(f"neural PSS run: {len(rows)} rows, max |UPSS| {max(abs(x) for x in u):.4g} pu")
PY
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
