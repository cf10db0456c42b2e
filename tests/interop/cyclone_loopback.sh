# Sourced by the Cyclone DDS interop tests: Cyclone on this host only, as
# stabnet's --local (UDP on 127.0.0.1, no multicast, unicast discovery to
# 127.0.0.1). The SPDP interval is 1 s instead of Cyclone's 30 s: a Cyclone
# participant that announced itself before a Fast DDS one started is
# otherwise found only at its next announcement (docs/PROTOCOL.md).
export CYCLONEDDS_URI='<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>100</MaxAutoParticipantIndex><SPDPInterval>1s</SPDPInterval><Peers><Peer Address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
