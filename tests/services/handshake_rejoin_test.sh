#!/usr/bin/env bash
# A secure service whose DDS Security handshake does not complete joins the
# domain again with a new participant (services/service_base.cpp,
# app/cosim_commands.cpp), and the service it then is serves runs.
#
# Fast DDS 2.9.1 leaves such a handshake unfinished for good now and then
# (docs/DEPLOY.md); that stall cannot be made on purpose. What this test
# makes instead: two namespace hosts, the plant on one and the CPSS on the
# other, and nftables on the CPSS's host dropping every unicast UDP packet
# that enters it. Participant announcements are multicast and still go
# through, so both sides discover each other and keep each other's lease,
# while every handshake message (unicast) to the CPSS's host is lost: the
# handshake stays unfinished as in the stall. Then:
#  1. within 30 s one of the two services warns that it joins the domain
#     again with a new participant, naming the other (the side of the
#     smaller GUID prefix gives up after 5 s, the other after 12 s);
#  2. the rule is removed; `stabnet run --mode external` (the controller on
#     the plant's host) ends stable with a trace byte-identical to --mode
#     direct, on the services, one of which is now a new participant.
# What it does not show: that a new participant gets past Fast DDS's own
# stall (seen across hosts; not reproducible here).
# Needs root, unshare, ip, nft and openssl: exit 77 (skipped) otherwise.
set -euo pipefail
STABNET=$1
SRC=$2
command -v nft > /dev/null && command -v openssl > /dev/null || { echo "needs nft and openssl: skipped"; exit 77; }
# shellcheck source=namespace_hosts.sh
source "$(dirname "$0")/namespace_hosts.sh"
make_hosts ha hb

DOMAIN=74
DDS=(--domain $DOMAIN --partition "rejoin-$$")
SCENARIO="$SRC/scenarios/cosim_cpss_a.yaml"
name=$(basename "$SCENARIO" .yaml)
"$SRC/scripts/make-security.sh" "$WORK/pki" plant:plant cpss:stabilizer orch:orchestrator > "$WORK/make-security.log"
timeout 60 "$STABNET" run "$SCENARIO" --mode direct --out "$WORK/direct" > /dev/null

# Unicast UDP into hb dropped; multicast (the participants' announcements) kept.
ip netns exec hb nft add table inet stabnet_rejoin
ip netns exec hb nft add chain inet stabnet_rejoin input '{ type filter hook input priority 0; policy accept; }'
ip netns exec hb nft add rule inet stabnet_rejoin input iifname eth0 meta pkttype unicast meta l4proto udp counter drop

on_bg ha "$WORK/plant.log" timeout 120 "$STABNET" plant "${DDS[@]}" --security "$WORK/pki/plant" --id rj-plant
on_bg hb "$WORK/cpss.log" timeout 120 "$STABNET" stabilizer --kind cpss "${DDS[@]}" --security "$WORK/pki/cpss" --id rj-cpss

rejoined=""
for _ in $(seq 300); do
  rejoined=$(grep -h "joining the domain again with a new participant" "$WORK/plant.log" "$WORK/cpss.log" || true)
  [ -n "$rejoined" ] && break
  sleep 0.1
done
[ -n "$rejoined" ] || { echo "no service joined again within 30 s of a handshake that could not complete"; exit 1; }
dropped=$(ip netns exec hb nft list chain inet stabnet_rejoin input | sed -n 's/.*counter packets \([0-9]*\).*/\1/p')
[ "${dropped:-0}" -gt 0 ] || { echo "the rule dropped no packet: the handshake was not blocked"; exit 1; }
echo "handshake blocked ($dropped unicast packets dropped into hb): $(echo "$rejoined" | head -1)"

ip netns exec hb nft delete table inet stabnet_rejoin
on ha timeout 90 "$STABNET" run "$SCENARIO" --mode external "${DDS[@]}" --security "$WORK/pki/orch" --out "$WORK/run" \
  > "$WORK/run.log" 2>&1 || { echo "the run after the re-join failed"; cat "$WORK/run.log"; exit 1; }
grep -q "^outcome    stable" "$WORK/run.log" || { echo "the run after the re-join did not end stable"; exit 1; }
cmp "$WORK/run/$name.csv" "$WORK/direct/$name.csv"
echo "after the re-join: the run on rj-plant and rj-cpss ended stable, trace byte-identical to --mode direct"
