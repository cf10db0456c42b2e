#!/usr/bin/env bash
# Packet loss made by the kernel: the three-process lockstep (plant,
# CPSS, controller) in a network namespace of the test's own, over UDP on
# its loopback only (a QoS file without the shared-memory transport, derived
# from the shipped one), with nftables dropping 0, 1, 10 and 30 % of the
# packets entering lo (both directions: every packet enters lo once). Each
# trace must be byte-identical to the in-process reference; the plant's
# lockstep wall time (its run summary's lockstep_wall_s) is printed beside
# the loss-free one. Speed is not asserted here (docs/PERFORMANCE.md has the
# measured figures); identity is. Then the same with 10 and 30 % of the
# datagrams duplicated by nftables (`dup to`): byte-identical, no step
# applied twice. Needs root and nft: exit 77 (skipped)
# otherwise. The namespace goes with the test's processes.
set -euo pipefail
STABNET=$1
SCENARIO=$2
QOS_SHIPPED=$3
if [ "$(id -u)" -ne 0 ] || ! command -v nft > /dev/null || ! command -v unshare > /dev/null; then
  echo "needs root, nft and unshare: skipped"
  exit 77
fi
if [ "${STABNET_IN_NETNS:-}" != 1 ]; then
  # Re-run this script inside a new network namespace (and mount namespace,
  # for nothing else to see): only lo exists there, down until set up.
  exec env STABNET_IN_NETNS=1 unshare --net --mount "$0" "$@"
fi
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
ip link set lo up
DOMAIN=54
name=$(basename "$SCENARIO" .yaml)

# UDP only: the shipped profiles without the shared-memory transport (the
# loss must hit every sample).
python3 "$(dirname "$0")/udp_only_qos.py" "$QOS_SHIPPED" "$WORK/udp_only.xml"

timeout 60 "$STABNET" run "$SCENARIO" --mode direct --out "$WORK/direct" > /dev/null

set_loss() {  # percent
  nft delete table inet stabnet_loss 2>/dev/null || true
  [ "$1" -eq 0 ] && return 0
  nft add table inet stabnet_loss
  nft add chain inet stabnet_loss input '{ type filter hook input priority 0; policy accept; }'
  nft add rule inet stabnet_loss input iifname lo numgen random mod 100 '<' "$1" counter drop
}

# The three processes of one run (a partition of its own), out to
# $WORK/TAG; the trace must be byte-identical to the reference. Returns once
# the --once services have ended too.
lockstep_run() {  # tag
  local partition="$1-$$"
  timeout 120 "$STABNET" plant --once --local --qos "$WORK/udp_only.xml" --domain $DOMAIN --partition "$partition" --id "$1-plant" \
    > "$WORK/plant-$1.log" 2>&1 &
  pids+=($!)
  timeout 120 "$STABNET" stabilizer --kind cpss --once --local --qos "$WORK/udp_only.xml" --domain $DOMAIN --partition "$partition" \
    --id "$1-cpss" > "$WORK/stabilizer-$1.log" 2>&1 &
  pids+=($!)
  timeout 120 "$STABNET" run "$SCENARIO" --mode external --local --qos "$WORK/udp_only.xml" --domain $DOMAIN --partition "$partition" \
    --out "$WORK/$1" > "$WORK/run-$1.log" 2>&1
  cmp "$WORK/$1/$name.csv" "$WORK/direct/$name.csv"
  for p in "${pids[@]}"; do timeout 20 tail --pid="$p" -f /dev/null || true; done
  pids=()
}

wall_of() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["lockstep_wall_s"])' "$1"; }
resent_of() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["samples"]["retransmitted_states"])' "$1"; }

base=""
for loss in 0 1 10 30; do
  set_loss $loss
  lockstep_run loss$loss
  dropped=0
  [ $loss -gt 0 ] && dropped=$(nft list table inet stabnet_loss | sed -n 's/.*counter packets \([0-9]*\).*/\1/p')
  wall=$(wall_of "$WORK/loss$loss/${name}_summary.json")
  resent=$(resent_of "$WORK/loss$loss/${name}_summary.json")
  [ -z "$base" ] && base=$wall
  ratio=$(python3 -c 'import sys; print(f"{float(sys.argv[1]) / float(sys.argv[2]):.2f}")' "$wall" "$base")
  if [ $loss -gt 0 ] && [ "$dropped" -eq 0 ]; then echo "$loss %: nftables dropped nothing"; exit 1; fi
  echo "loss $loss %: trace byte-identical ($(wc -l < "$WORK/direct/$name.csv") rows); $dropped packets dropped, $resent states sent again; lockstep ${wall} s = ${ratio} x the loss-free run"
done
set_loss 0

# Duplication made by the kernel: nftables copies 10 and 30 % of the UDP
# datagrams leaving through lo (`dup to`: the copy is delivered too). Every
# copy carries an RTPS sequence number its reader has already seen, so the
# trace must be byte-identical and no step applied twice; what reached
# stabnet's own duplicate check (Fast DDS drops a sequence number it has
# seen, so normally none) is printed from the run summary.
set_dup() {  # percent
  nft delete table ip stabnet_dup 2>/dev/null || true
  [ "$1" -eq 0 ] && return 0
  nft add table ip stabnet_dup
  nft add chain ip stabnet_dup output '{ type filter hook output priority 0; policy accept; }'
  nft add rule ip stabnet_dup output oifname lo meta l4proto udp numgen random mod 100 '<' "$1" counter dup to 127.0.0.1
}
counter_of() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["samples"][sys.argv[2]])' "$1" "$2"; }
for dup in 10 30; do
  set_dup $dup
  lockstep_run dup$dup
  copies=$(nft list table ip stabnet_dup | sed -n 's/.*counter packets \([0-9]*\).*/\1/p')
  [ "$copies" -gt 0 ] || { echo "duplication $dup %: nftables copied nothing"; exit 1; }
  summary="$WORK/dup$dup/${name}_summary.json"
  echo "duplication $dup %: trace byte-identical; $copies datagrams copied by the kernel; reached the plant's gate as a second answer: $(counter_of "$summary" dropped_duplicate), as an old step: $(counter_of "$summary" dropped_stale) (each dropped, counted); states sent again: $(counter_of "$summary" retransmitted_states); lockstep $(wall_of "$summary") s"
done
set_dup 0
