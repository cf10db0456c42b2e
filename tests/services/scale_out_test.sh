#!/usr/bin/env bash
# Scale-out: `stabnet orchestrate --mode external --jobs N` spreads its runs
# over every plant and stabilizer service it finds, as a work queue. Three
# namespace hosts each run a plant and the none, cpss and ann stabilizers;
# the orchestrator is on a fourth (namespace_hosts.sh: own /dev/shm, a
# bridge, 198.18.0.0/24, multicast discovery, no --local).
#  1. With 3 workers on 3 worker hosts: two seeds train at once on the
#     services their workers claim (each identifier's record names the ann
#     service that trained it), the validation runs are spread over all
#     three plants (the run records say where each ran), and every record,
#     model and trace is byte-identical to the embedded run.
#  2. Validation again from the same trained models on 1, 2 and 3 worker
#     hosts (the others' services stopped): the wall times, printed.
#  3. A plant killed (SIGKILL) in the middle of the validation: its run is
#     started again on another host's services, the record says why, and
#     the traces are still those of the embedded run.
# Needs root: exit 77 (skipped) otherwise.
set -euo pipefail
STABNET=$1
SRC=$2
# shellcheck source=namespace_hosts.sh
source "$(dirname "$0")/namespace_hosts.sh"  # re-runs this script in a namespace of its own; make_hosts, on
make_hosts w1 w2 w3 orch

DOMAIN=62
PARTITION="so-$$-$RANDOM"
DDS=(--domain $DOMAIN --partition "$PARTITION")
S="$SRC/scenarios"
cat > "$WORK/short.yaml" <<YAML
experiment: short_scale_out
description: shortened study, its runs spread over three hosts
identification: {scenario: $S/kharrazi2015_identification.yaml}
identifier: {max_epochs: 30}
controller:
  training: [$S/kharrazi2015_training.yaml]
  episodes: 1
  variants: [{name: n1, horizon: 1}]
validation:
  scenarios: [$S/kharrazi2015_a.yaml, $S/kharrazi2015_b.yaml, $S/kharrazi2015_c.yaml]
  held_out: [$S/kharrazi2015_heldout_trip.yaml, $S/kharrazi2015_heldout_p07.yaml, $S/kharrazi2015_heldout_weak.yaml]
  stabilizers:
    - {name: none, kind: none}
    - {name: cpss, kind: cpss, K: 9.5, Tw: 1.4, T1: 0.154, T2: 0.033, VSmax: 0.1, VSmin: -0.1}
    - {name: n1, kind: ann, variant: n1}
seeds: [3, 4]
YAML
RUNS=24  # 6 scenarios x (none, cpss, n1 of each seed)

timeout 300 "$STABNET" orchestrate "$WORK/short.yaml" --mode embedded --domain $DOMAIN --partition "$PARTITION-ref" \
  --out "$WORK/embedded" --no-figures > "$WORK/embedded.log" 2>&1

# start_host HOST: a plant and the three stabilizers on HOST; their pids in host_pids[HOST].
declare -A host_pids
start_host() {
  local h=$1 list=""
  on_bg "$h" "$WORK/$h-plant.log" timeout 500 "$STABNET" plant "${DDS[@]}" --id "$h-plant"
  list+="$BG_PID"
  for kind in none cpss ann; do
    on_bg "$h" "$WORK/$h-$kind.log" timeout 500 "$STABNET" stabilizer --kind $kind "${DDS[@]}" --id "$h-$kind"
    list+=" $BG_PID"
  done
  host_pids[$h]=$list
}
stop_host() {
  local p
  for p in ${host_pids[$1]}; do kill "$p" 2>/dev/null || true; done
  for p in ${host_pids[$1]}; do wait "$p" 2>/dev/null || true; done
  host_pids[$1]=""
}
same_traces() {  # DIR: every trace equal to the embedded run's
  local n=0 f
  for f in "$WORK"/embedded/traces/*.csv; do
    cmp "$f" "$1/traces/$(basename "$f")"
    n=$((n + 1))
  done
  [ $n -eq $RUNS ] || { echo "expected $RUNS traces, got $n"; exit 1; }
}
# plants_used DIR: the distinct plant services of DIR's runs.
plants_used() {
  python3 -c 'import json, sys
runs = json.load(open(sys.argv[1] + "/metrics.json"))["runs"]
print(" ".join(sorted({r["via"].split(" ")[1] for r in runs})))' "$1"
}
millis() { echo $(($(date +%s%N) / 1000000)); }

for h in w1 w2 w3; do start_host $h; done

# 1. Everything, 3 workers over 3 hosts.
on orch timeout 300 "$STABNET" orchestrate "$WORK/short.yaml" --mode external --jobs 3 "${DDS[@]}" --out "$WORK/three" \
  --no-figures > "$WORK/three.log" 2>&1
# The two seeds train at once, each on the services its worker claims.
for seed in 3 4; do
  for f in identification.csv n1/controller.json n1/controller_training.csv; do
    cmp "$WORK/three/seed_$seed/$f" "$WORK/embedded/seed_$seed/$f"
  done
done
trainers=$(python3 -c 'import json, sys
print(" ".join(json.load(open(f"{sys.argv[1]}/seed_{s}/identifier.json"))["training"]["trained_by"] for s in (3, 4)))' "$WORK/three")
for t in $trainers; do
  case $t in w[123]-ann) ;; *) echo "an identifier was trained by '$t', not by a worker host's ann service"; exit 1 ;; esac
done
same_traces "$WORK/three"
used=$(plants_used "$WORK/three")
[ "$used" = "w1-plant w2-plant w3-plant" ] || { echo "the runs went to '$used', not to all three plants"; exit 1; }
echo "3 workers, 3 hosts: $RUNS runs on $used, traces byte-identical to the embedded run; seeds 3 and 4's identifiers trained by $trainers"

# 2. Validation only (the phases reused), on 3, 2, then 1 worker hosts.
validate() {  # TAG JOBS: validation from the trained models; prints its wall time in ms
  cp -r "$WORK/three" "$WORK/$1"
  rm -rf "$WORK/$1/traces" "$WORK/$1/metrics.json"
  local t0
  t0=$(millis)
  on orch timeout 300 "$STABNET" orchestrate "$WORK/short.yaml" --mode external --jobs "$2" "${DDS[@]}" --out "$WORK/$1" \
    --no-figures > "$WORK/$1.log" 2>&1
  echo $(($(millis) - t0))
}
wall3=$(validate v3 3)
same_traces "$WORK/v3"
stop_host w3
wall2=$(validate v2 2)
same_traces "$WORK/v2"
[ "$(plants_used "$WORK/v2")" = "w1-plant w2-plant" ] || { echo "2 hosts: runs on $(plants_used "$WORK/v2")"; exit 1; }
stop_host w2
wall1=$(validate v1 1)
same_traces "$WORK/v1"
echo "validation wall time ($RUNS runs, this machine's 2 cores shared by every host): 1 host ${wall1} ms, 2 hosts ${wall2} ms, 3 hosts ${wall3} ms"

# 3. A plant killed mid-validation: its run goes to another host.
start_host w2
start_host w3
cp -r "$WORK/three" "$WORK/kill"
rm -rf "$WORK/kill/traces" "$WORK/kill/metrics.json"
on_bg orch "$WORK/kill.log" timeout 300 "$STABNET" orchestrate "$WORK/short.yaml" --mode external --jobs 3 "${DDS[@]}" \
  --out "$WORK/kill" --no-figures
orch=$BG_PID
# Once w2's plant is in a run, kill it. Its log names each run as it ends;
# the workers keep every plant busy while runs are left, so 0.3 s after its
# second validation run ended it is in its third (each takes about 1 s here).
ended() { grep -c '^run ' "$WORK/w2-plant.log" 2>/dev/null || true; }
before=$(ended)
for _ in $(seq 600); do
  [ "$(ended)" -ge $((before + 2)) ] && break
  sleep 0.05
done
sleep 0.3
# The plant's timeout wrapper is the first pid of the host; kill the plant itself.
pkill -KILL -P "${host_pids[w2]%% *}"
wait $orch || { echo "the orchestrator failed after w2's plant was killed"; exit 1; }
same_traces "$WORK/kill"
requeued=$(python3 -c 'import json, sys
runs = json.load(open(sys.argv[1] + "/metrics.json"))["runs"]
print(sum(1 for r in runs if r["requeued"]))' "$WORK/kill")
[ "$requeued" -ge 1 ] || { echo "no run was started again after w2's plant was killed"; grep -n "w2" "$WORK/kill.log" | tail; exit 1; }
if python3 -c 'import json, sys
runs = json.load(open(sys.argv[1] + "/metrics.json"))["runs"]
sys.exit(0 if any(r["requeued"] and r["via"].split(" ")[1] == "w2-plant" for r in runs) else 1)' "$WORK/kill"; then
  echo "a re-queued run is recorded on the killed plant"; exit 1
fi
grep -Eq "Runs started again: [0-9]+ after a service was lost" "$WORK/kill/report.md"
echo "w2's plant killed mid-validation: $requeued run(s) started again elsewhere ($(grep -m1 -o 'plant w2-plant lost[^;]*' "$WORK/kill.log" || true)); traces byte-identical to the embedded run"
