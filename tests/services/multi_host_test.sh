#!/usr/bin/env bash
# Four hosts made of network namespaces, as a user would deploy them on four
# machines: the plant; the CPSS (and the no-PSS stabilizer the horizon
# phase's sensitivity run uses); the neural PSS (which also trains the
# identifier and the online controllers); and the orchestrator. Each host
# has its own loopback, its own /dev/shm (so Fast DDS's shared-memory
# transport cannot join them) and one veth to a bridge;
# addresses 198.18.0.1-4/24; default multicast discovery, no --local (the
# multi-host participant profile). A shortened version of the shipped
# experiment (identification, the identifier, the published 1-step controller
# and one trained over a horizon, validation) runs across them; its records,
# models and traces must be byte-identical to the same experiment run
# embedded (every service in the orchestrator's process, as `stabnet run`
# does).
# Everything lives in a network and mount namespace of the test's own
# (unshare): the bridge, the veths, the hosts' namespaces and their /dev/shm
# go when the test ends, however it ends. Needs root: exit 77 (skipped)
# otherwise.
# With a third argument --security, every process runs in the secure mode
# (DDS Security, docs/DEPLOY.md) with an identity of its own, made by
# scripts/make-security.sh: the shipped experiment, shortened, across hosts
# for the legitimate services.
set -euo pipefail
STABNET=$1
SRC=$2
SECURE=${3:-}
# shellcheck source=namespace_hosts.sh
source "$(dirname "$0")/namespace_hosts.sh"  # re-runs this script in a namespace of its own; make_hosts, on
make_hosts plant cpss ann orch

DOMAIN=61
PARTITION="mh-$$-$RANDOM"
# identity NAME: the --security option of the process NAME (none without --security)
identity() { :; }
if [ "$SECURE" = --security ]; then
  DOMAIN=72
  PARTITION="mhs-$$-$RANDOM"
  "$SRC/scripts/make-security.sh" "$WORK/pki" plant:plant cpss:stabilizer none:stabilizer ann:stabilizer \
    orch:orchestrator > "$WORK/make-security.log"
  identity() { echo "--security $WORK/pki/$1"; }
  # Every participant's discovery and authentication events, in one file
  # (shown on failure): a handshake that never completes is seen there.
  export STABNET_DDS_DISCOVERY_LOG="$WORK/dds-discovery.log"
elif [ -n "$SECURE" ]; then
  echo "unknown option $SECURE (--security or nothing)"
  exit 2
fi
DDS=(--domain $DOMAIN --partition "$PARTITION")
S="$SRC/scenarios"
cat > "$WORK/short.yaml" <<YAML
experiment: short_multi_host
description: shortened study, one service per namespace host
identification:
  scenario: $S/kharrazi2015_identification.yaml
  signal: {kind: multisine, band_low_Hz: 0.1, band_high_Hz: 3.0, min: -0.05, max: 0.05, sinusoids: 30, trials: 10}
identifier: {max_epochs: 30}
controller:
  training: [$S/kharrazi2015_training.yaml]
  training_points: [{label: P0.8, set: {operating_point.P: 0.8}}, {label: P0.95, set: {operating_point.P: 0.95}}]
  episodes: 1
  umax: 0.1
  variants:
    - {name: n1, horizon: 1, learning_rate: 0.05}
    - {name: nh, method: horizon, sample_time: 0.02, horizon: 30, discount: 0.985, effort_weight: 0.01,
       epochs_per_round: 2, rounds: 1, backtracks: 1, max_epochs: 20, free_run_epochs: 5, imitation_restarts: 1}
validation:
  scenarios: [$S/kharrazi2015_a.yaml, $S/kharrazi2015_c.yaml]
  held_out: [$S/kharrazi2015_heldout_trip.yaml]
  stabilizers:
    - {name: none, kind: none}
    - {name: cpss, kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, VSmax: 0.1, VSmin: -0.1}
    - {name: n1, kind: ann, variant: n1}
    - {name: nh, kind: ann, variant: nh, assurance: {residual_hold: 1.5}}
report: {baseline: cpss, candidate: nh}
seeds: [7]
YAML

# The reference: the same experiment embedded, in this (test) namespace.
timeout 300 "$STABNET" orchestrate "$WORK/short.yaml" --mode embedded --domain $DOMAIN --partition "$PARTITION-ref" \
  --out "$WORK/embedded" --no-figures > "$WORK/embedded.log" 2>&1

on_bg plant "$WORK/plant.log" timeout 400 "$STABNET" plant "${DDS[@]}" $(identity plant) --id mh-plant
on_bg cpss "$WORK/stabilizer-cpss.log" timeout 400 "$STABNET" stabilizer --kind cpss "${DDS[@]}" $(identity cpss) --id mh-cpss
# The horizon phase's sensitivity run has no PSS: the none stabilizer, on the CPSS's host.
on_bg cpss "$WORK/stabilizer-none.log" timeout 400 "$STABNET" stabilizer --kind none "${DDS[@]}" $(identity none) --id mh-none
on_bg ann "$WORK/stabilizer-ann.log" timeout 400 "$STABNET" stabilizer --kind ann "${DDS[@]}" $(identity ann) --id mh-ann
start=$(date +%s%N)
on orch timeout 300 "$STABNET" orchestrate "$WORK/short.yaml" --mode external "${DDS[@]}" $(identity orch) --out "$WORK/hosts" --no-figures \
  > "$WORK/orchestrate.log" 2>&1
wall_ms=$((($(date +%s%N) - start) / 1000000))
grep -q "report .*report.html" "$WORK/orchestrate.log"
# The lockstep crossed the wire: the plant host's interface carried it.
plant_rx=$(ip -n plant -j -s link show eth0 | python3 -c 'import json, sys; print(json.load(sys.stdin)[0]["stats64"]["rx"]["bytes"])')
[ "$plant_rx" -gt 1000000 ] || { echo "the plant host received only $plant_rx bytes on its interface"; exit 1; }

# Where the phases and runs ran, from their records: over DDS on the other hosts.
grep -q "identification.*over DDS" "$WORK/orchestrate.log"
grep -q "training on service mh-ann over DDS" "$WORK/orchestrate.log"
grep -q '"trained_by": "mh-ann"' "$WORK/hosts/seed_7/identifier.json"
grep -q '"via": "dds-external mh-plant + mh-ann"' "$WORK/hosts/metrics.json"
grep -q '"via": "dds-external mh-plant + mh-cpss"' "$WORK/hosts/metrics.json"
if grep -q '"via": "dds-embedded' "$WORK/hosts/metrics.json"; then echo "a run did not leave the orchestrator's host"; exit 1; fi

# The same records, models and traces as the embedded run, byte for byte.
n=0
for f in identification.csv identifier.json n1/controller.json n1/controller_training.csv nh/identifier.json \
         nh/controller.json nh/identification_1.csv nh/identification_2.csv; do
  # identifier.json says who trained it (the service or this process) and how long it took: compare the rest.
  case "$f" in
    *.json) python3 - "$WORK/hosts/seed_7/$f" "$WORK/embedded/seed_7/$f" <<'PY'
import json, sys
def strip(j):
    if isinstance(j, dict):
        return {k: strip(v) for k, v in j.items() if k not in ("trained_by", "wall_s")}
    if isinstance(j, list):
        return [strip(v) for v in j]
    return j
a, b = (strip(json.load(open(p))) for p in sys.argv[1:3])
if a != b:
    sys.exit(sys.argv[1] + ": differs from the embedded run's")
PY
      ;;
    *) cmp "$WORK/hosts/seed_7/$f" "$WORK/embedded/seed_7/$f" ;;
  esac
  n=$((n + 1))
done
t=0
for f in "$WORK"/embedded/traces/*.csv; do
  cmp "$f" "$WORK/hosts/traces/$(basename "$f")"
  t=$((t + 1))
done
[ $t -eq 12 ] || { echo "expected 12 traces (3 scenarios x none, cpss, n1, nh), got $t"; exit 1; }
if [ "$SECURE" = --security ]; then
  # Which participants joined the domain again after a stalled handshake
  # (services: their logs; the orchestrator: its own): counted, not failed.
  rejoins=$(cat "$WORK"/*.log | grep -c "joining the domain again with a new participant" || true)
  grep -h "joining the domain again with a new participant" "$WORK"/*.log || true
  echo -n "DDS Security, an identity per process ($rejoins re-join(s) after a stalled handshake): "
fi
echo "four namespace hosts (plant, cpss, ann, orchestrator; own /dev/shm, multicast discovery): $n records and models and $t traces byte-identical to the embedded run; orchestrate took ${wall_ms} ms; the plant host received $((plant_rx / 1000000)) MB on its interface"
