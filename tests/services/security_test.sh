#!/usr/bin/env bash
# Secure mode (DDS Security; scripts/make-security.sh, docs/DEPLOY.md): in a
# network namespace of the test's own, over UDP on its loopback only (a QoS
# file without the shared-memory transport, so that everything crosses lo,
# where the test captures it):
#  1. without security, the lockstep of `stabnet run --mode external` carries
#     the run's name and its partition in plain text (the capture finds
#     them: the check below can fail);
#  2. with security (plant, CPSS and orchestrator each with an identity of
#     its own), the trace is byte-identical to the in-process reference and
#     the capture finds none of them; an intruder stabilizer with a
#     certificate of another CA runs beside it all the while and is never
#     chosen or heard;
#  3. nobody without a valid identity and permissions gets a command or an
#     output accepted, each tried against a plant and stabilizer of its own:
#     a stabilizer of another CA; one whose permissions are signed by
#     another CA (a forgery); an observer (valid, but not allowed to
#     publish) posing as a stabilizer; an orchestrator of another CA, after
#     which a legitimate one still finds the same --once services unused;
#  4. a security directory without its files is refused with the files named.
# Needs root, unshare and openssl: exit 77 (skipped) otherwise. To look into
# a failure: KEEP_LOGS=DIR keeps every log, KEEP_CAPTURE=DIR the two
# captures' summaries (with the first frames that held each marker).
set -euo pipefail
STABNET=$1
SRC=$2
if [ "$(id -u)" -ne 0 ] || ! command -v unshare > /dev/null || ! command -v openssl > /dev/null; then
  echo "needs root, unshare and openssl: skipped"
  exit 77
fi
if [ "${STABNET_IN_NETNS:-}" != 1 ]; then
  exec env STABNET_IN_NETNS=1 unshare --net --mount "$0" "$@"
fi
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
[ -n "${KEEP_LOGS:-}" ] && trap 'cp "$WORK"/*.log "$KEEP_LOGS"/ 2>/dev/null; cleanup' EXIT
ip link set lo up
DOMAIN=57
SCENARIO="$SRC/scenarios/cosim_cpss_a.yaml"
name=$(basename "$SCENARIO" .yaml)
MAKE_SECURITY="$SRC/scripts/make-security.sh"

python3 "$(dirname "$0")/udp_only_qos.py" "$SRC/services/dds/stabnet_qos.xml" "$WORK/udp_only.xml"
DDS=(--domain $DOMAIN --local --qos "$WORK/udp_only.xml")

# Identities: the legitimate CA's, and an intruder's CA with the same names.
"$MAKE_SECURITY" "$WORK/sec" plant:plant cpss:stabilizer orch:orchestrator spy:observer forger:stabilizer \
  plant2:plant cpss2:stabilizer plant3:plant cpss3:stabilizer plant4:plant cpss4:stabilizer > "$WORK/make-security.log"
"$MAKE_SECURITY" "$WORK/rogue" cpss:stabilizer orch:orchestrator forger:stabilizer > "$WORK/make-rogue.log"
# The forger: a certificate of the legitimate CA, permissions (publish
# everything a stabilizer may) signed by the intruder's CA, and that CA as
# its permissions CA (with its governance), so that its own participant starts.
cp "$WORK/rogue/forger/permissions.p7s" "$WORK/rogue/forger/permissions_ca.pem" "$WORK/rogue/forger/governance.p7s" \
  "$WORK/sec/forger/"

timeout 60 "$STABNET" run "$SCENARIO" --mode direct --out "$WORK/direct" > /dev/null

# The run's name (in every state and output sample) and the partition (in
# every endpoint's discovery data). Not the topic names: the permissions
# document, which lists them, travels in clear in the authentication
# handshake, as DDS Security specifies (certificates and permissions are
# public credentials; what they protect is the data).
# What must not be readable on the wire: the run's name and partition, and
# values of the run itself, as the plant's states and records and the
# stabilizer's outputs carry them (8-byte little-endian doubles, taken from
# the reference trace: the electrical power 1.5 s in, the speed deviation
# and the stabilizer's output 2.5 s in). Without security each must be seen.
mapfile -t VALUES < <(python3 - "$WORK/direct/$name.csv" <<'PY'
import csv, struct, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for col, k in (("Pe_pu", 150), ("dw_pu", 250), ("upss_pu", 250)):
    v = float(rows[k][col])
    if v == 0.0:
        sys.exit(f"{col} is 0 at row {k}: not a value to look for")
    print("hex:" + struct.pack("<d", v).hex())
PY
)
[ ${#VALUES[@]} -eq 3 ] || { echo "could not take three values from the reference trace"; exit 1; }
MARKERS=(secretrun private-lockstep "${VALUES[@]}")
capture_start() {  # tag
  rm -f "$WORK/stop-$1"
  timeout 200 python3 "$(dirname "$0")/capture.py" lo "$WORK/capture-$1.json" "$WORK/stop-$1" 180 "${MARKERS[@]}" &
  capture_pid=$!
  pids+=($capture_pid)
  for _ in $(seq 100); do [ -f "$WORK/capture-$1.json.ready" ] && return 0; sleep 0.1; done
  echo "the capture did not start"
  exit 1
}
capture_stop() {
  touch "$WORK/stop-$1"
  wait $capture_pid
}
# A --once plant and CPSS in a partition, with identities (or none: "").
services_up() {  # partition plant-identity-dir stabilizer-identity-dir log-prefix
  local part=$1 plant_sec=() stab_sec=()
  [ -n "$2" ] && plant_sec=(--security "$2")
  [ -n "$3" ] && stab_sec=(--security "$3")
  timeout 90 "$STABNET" plant --once "${DDS[@]}" --partition "$part" --id plant "${plant_sec[@]}" > "$WORK/$4-plant.log" 2>&1 &
  pids+=($!)
  timeout 90 "$STABNET" stabilizer --kind cpss --once "${DDS[@]}" --partition "$part" --id cpss "${stab_sec[@]}" \
    > "$WORK/$4-stabilizer.log" 2>&1 &
  pids+=($!)
}
wall_of() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["lockstep_wall_s"])' "$1"; }

# 1. Without security: the names are on the wire.
capture_start plain
services_up private-lockstep "" "" plain
timeout 60 "$STABNET" run "$SCENARIO" --mode external "${DDS[@]}" --partition private-lockstep --run-id secretrun --out "$WORK/plain" \
  > "$WORK/plain-run.log" 2>&1
capture_stop plain
cmp "$WORK/plain/$name.csv" "$WORK/direct/$name.csv"

# 2. Secure, with an intruder of another CA beside the legitimate stabilizer.
timeout 90 "$STABNET" stabilizer --kind cpss "${DDS[@]}" --partition private-lockstep --id intruder --security "$WORK/rogue/cpss" \
  > "$WORK/intruder.log" 2>&1 &
intruder_pid=$!
pids+=($intruder_pid)
capture_start secure
services_up private-lockstep "$WORK/sec/plant" "$WORK/sec/cpss" secure
timeout 60 "$STABNET" run "$SCENARIO" --mode external "${DDS[@]}" --partition private-lockstep --run-id secretrun --out "$WORK/secure" \
  --security "$WORK/sec/orch" > "$WORK/secure-run.log" 2>&1
capture_stop secure
[ -n "${KEEP_CAPTURE:-}" ] && cp "$WORK"/capture-*.json "$KEEP_CAPTURE"/
cmp "$WORK/secure/$name.csv" "$WORK/direct/$name.csv"
python3 - "$WORK/capture-plain.json" "$WORK/capture-secure.json" "$WORK/secure/${name}_summary.json" <<'PY'
import json, sys
plain, secure, summary = (json.load(open(p)) for p in sys.argv[1:4])
for c in (plain, secure):
    if c["udp_frames"] < 1000:
        sys.exit(f"the capture saw only {c['udp_frames']} UDP frames on lo")
for tag, c in (("without", plain), ("with", secure)):
    if c["kernel_drops"]:
        sys.exit(f"the capture of the run {tag} security dropped {c['kernel_drops']} frames "
                 f"(receive buffer {c['receive_buffer_bytes']} bytes): it cannot show what crossed lo")
missing = [m for m, n in plain["hits"].items() if not n]
if missing:
    sys.exit("without security the capture should find every marker in plain text; not found: " + ", ".join(missing))
seen = {m: n for m, n in secure["hits"].items() if n}
if seen:
    sys.exit("secure mode, yet in plain text on lo: " + ", ".join(f"'{m}' in {n} frames" for m, n in seen.items()))
if summary["stabilizer_id"] != "cpss":
    sys.exit(f"the secure run used stabilizer {summary.get('stabilizer_id')}, not the legitimate cpss")
bad = {k: v for k, v in summary["samples"].items() if k.startswith("dropped") and v}
if bad:
    sys.exit(f"the plant rejected samples in the secure run (someone else was heard): {bad}")
print("without security: " + ", ".join(f"'{m}' in {n} of {plain['udp_frames']} UDP frames" for m, n in plain["hits"].items()))
print(f"with security: none of them in {secure['udp_frames']} UDP frames; trace byte-identical; no sample rejected; "
      f"no frame dropped by either capture")
PY
if grep -q "run secretrun" "$WORK/intruder.log"; then echo "the intruder stabilizer took part in the run"; exit 1; fi
kill $intruder_pid 2>/dev/null || true
echo "lockstep wall time: $(wall_of "$WORK/plain/${name}_summary.json") s without security, $(wall_of "$WORK/secure/${name}_summary.json") s with"

# 3. Intruders, each against a plant and stabilizer of its own (at once).
refused() {  # partition plant-identity stabilizer-identity-dir orchestrator-identity-dir log
  local part=$1 plant_dir=$2 stab_dir=$3 orch_dir=$4 log=$5
  services_up "$part" "$plant_dir" "$stab_dir" "$log"
  if timeout 60 "$STABNET" run "$SCENARIO" --mode external "${DDS[@]}" --partition "$part" --out "$WORK/$log" \
       --security "$orch_dir" > "$WORK/$log-run.log" 2>&1; then
    echo "$log: the run completed: the intruder was accepted"
    return 1
  fi
}
refused rogue-stabilizer "$WORK/sec/plant2" "$WORK/rogue/cpss" "$WORK/sec/orch" rogue_stabilizer &
r1=$!
refused forged-permissions "$WORK/sec/plant3" "$WORK/sec/forger" "$WORK/sec/orch" forged &
r2=$!
refused observer "$WORK/sec/plant4" "$WORK/sec/spy" "$WORK/sec/orch" observer &
r3=$!
# The rogue orchestrator: legitimate plant and stabilizer, --once.
services_up rogue-orch "$WORK/sec/plant" "$WORK/sec/cpss2" rogue_orch
if timeout 60 "$STABNET" run "$SCENARIO" --mode external "${DDS[@]}" --partition rogue-orch --out "$WORK/rogue_orch" \
     --security "$WORK/rogue/orch" > "$WORK/rogue_orch-run.log" 2>&1; then
  echo "rogue orchestrator: the run completed"
  exit 1
fi
wait $r1
wait $r2
wait $r3
grep -q "no idle stabilizer of kind 'cpss' found" "$WORK/rogue_stabilizer-run.log"
grep -q "no idle stabilizer of kind 'cpss' found" "$WORK/forged-run.log"
grep -q "no idle stabilizer of kind 'cpss' found" "$WORK/observer-run.log"
grep -q "no idle plant found within .*no stabnet service answered" "$WORK/rogue_orch-run.log"
# The observer's own DDS refused it a stabilizer's writer.
grep -q "failed on stabnet/.* (DDS Security: the permissions of .*/spy may not allow publishing" "$WORK/observer-stabilizer.log"
# The legitimate orchestrator still finds the --once services unused, and runs.
timeout 60 "$STABNET" run "$SCENARIO" --mode external "${DDS[@]}" --partition rogue-orch --out "$WORK/after_rogue" \
  --security "$WORK/sec/orch" > "$WORK/after_rogue-run.log" 2>&1
cmp "$WORK/after_rogue/$name.csv" "$WORK/direct/$name.csv"
echo "refused: a stabilizer of another CA, one with permissions signed by another CA, an observer posing as a stabilizer (its own DDS refused it: $(grep -o "failed on stabnet/[a-z_]*" "$WORK/observer-stabilizer.log" | head -n 1)), an orchestrator of another CA; the legitimate orchestrator then ran on the same services, trace byte-identical"

# 4. A directory without the files: refused, each missing file named.
mkdir -p "$WORK/empty"
if "$STABNET" plant --once "${DDS[@]}" --partition empty --security "$WORK/empty" > "$WORK/empty.log" 2>&1; then
  echo "a plant started with an empty security directory"
  exit 1
fi
for f in identity_ca.pem permissions_ca.pem governance.p7s permissions.p7s cert.pem key.pem; do
  grep -q "$WORK/empty/$f: missing" "$WORK/empty.log" || { echo "the error does not name $f:"; cat "$WORK/empty.log"; exit 1; }
done
echo "an empty security directory: refused, its six missing files named"
