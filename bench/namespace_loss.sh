#!/usr/bin/env bash
# The lockstep between namespace hosts under packet loss (issue 14's
# measurement): three hosts of Linux network namespaces joined by a bridge
# (tests/services/namespace_hosts.sh: 198.18.0.1-3, default multicast
# discovery, no --local), a plant service, a CPSS service and `stabnet run
# scenarios/cosim_cpss_a.yaml --mode external` on each of them; nftables in
# every host drops N % of the packets entering its interface
# (`numgen random mod 100 < N drop`). Prints, per loss, the plant's lockstep
# wall time (lockstep_wall_s of the run summary), its ratio to the loss-free
# run of the same invocation, the states sent again, and whether the trace
# is byte-identical to --mode direct, and exits 1 after the last loss if a
# trace differed (ctest packet_loss_between_namespace_hosts runs it so; the
# speed is not asserted there, docs/PERFORMANCE.md has the figures). Needs
# root: 77 (skipped) otherwise.
#   bench/namespace_loss.sh STABNET [SOURCE_DIR] [LOSSES...]
set -euo pipefail
# Re-runs this script, with its arguments, in a namespace of its own.
# shellcheck source=../tests/services/namespace_hosts.sh
source "$(dirname "$0")/../tests/services/namespace_hosts.sh"
STABNET=$(realpath "$1")
SRC=$(realpath "${2:-$(dirname "$0")/..}")
shift $(($# >= 2 ? 2 : $#))
LOSSES=("$@")
[ ${#LOSSES[@]} -gt 0 ] || LOSSES=(0 1 10 30)
command -v nft > /dev/null || { echo "needs nft (nftables): skipped"; exit 77; }
make_hosts plant cpss orch
DOMAIN=67
SCENARIO="$SRC/scenarios/cosim_cpss_a.yaml"
name=$(basename "$SCENARIO" .yaml)
timeout 60 "$STABNET" run "$SCENARIO" --mode direct --out "$WORK/direct" > /dev/null

set_loss() {  # percent, on every host's interface
  local h
  for h in plant cpss orch; do
    ip netns exec $h nft delete table inet stabnet_loss 2>/dev/null || true
    [ "$1" -eq 0 ] && continue
    ip netns exec $h nft add table inet stabnet_loss
    ip netns exec $h nft add chain inet stabnet_loss input '{ type filter hook input priority 0; policy accept; }'
    ip netns exec $h nft add rule inet stabnet_loss input iifname eth0 numgen random mod 100 '<' "$1" counter drop
  done
}
base=""
differed=()
for loss in "${LOSSES[@]}"; do
  set_loss "$loss"
  partition="nsloss-$loss-$$"
  DDS=(--domain $DOMAIN --partition "$partition")
  on_bg plant "$WORK/plant-$loss.log" timeout 120 "$STABNET" plant --once "${DDS[@]}" --id "nl-plant-$loss"
  plant_pid=$BG_PID
  on_bg cpss "$WORK/cpss-$loss.log" timeout 120 "$STABNET" stabilizer --kind cpss --once "${DDS[@]}" --id "nl-cpss-$loss"
  cpss_pid=$BG_PID
  on orch timeout 120 "$STABNET" run "$SCENARIO" --mode external "${DDS[@]}" --out "$WORK/loss$loss" > "$WORK/run-$loss.log" 2>&1
  same=identical
  cmp -s "$WORK/loss$loss/$name.csv" "$WORK/direct/$name.csv" || { same=DIFFERENT; differed+=("$loss %"); }
  summary="$WORK/loss$loss/${name}_summary.json"
  wall=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["lockstep_wall_s"])' "$summary")
  resent=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["samples"]["retransmitted_states"])' "$summary")
  [ -z "$base" ] && base=$wall
  ratio=$(python3 -c 'import sys; print(f"{float(sys.argv[1]) / float(sys.argv[2]):.2f}")' "$wall" "$base")
  echo "loss $loss % on every host: trace $same; $resent states sent again; lockstep ${wall} s = ${ratio} x the first (loss-free) run"
  for p in $plant_pid $cpss_pid; do timeout 20 tail --pid="$p" -f /dev/null || true; done
done
set_loss 0
[ ${#differed[@]} -eq 0 ] || { echo "traces different from --mode direct at loss ${differed[*]}"; exit 1; }
