# Sourced by the multi-host test scripts (after STABNET and SRC are set):
# hosts made of Linux network namespaces, all inside a network and mount
# namespace of the test's own, so the bridge, the veths, the hosts and
# their /dev/shm go when the test ends, however it ends.
#   make_hosts NAME...   one host per name: its own loopback and one veth
#                        (eth0) to a bridge, addresses 198.18.0.1, .2, ...
#   on HOST CMD...       runs CMD on HOST with the host's /dev/shm: one per
#                        host, shared by its processes as on a machine (Fast
#                        DDS takes processes with the same addresses for one
#                        host and joins them by shared memory: a /dev/shm per
#                        process would leave them deaf to each other), and
#                        none shared between hosts
#   on_bg HOST LOG CMD...  the same in the background, output to LOG; its
#                        pid (CMD's own: the chain execs) in BG_PID and pids
# Needs root, unshare and iproute2: exits 77 (skipped) otherwise. Also
# sources processes.sh (WORK, pids, the exit trap).
if [ "$(id -u)" -ne 0 ] || ! command -v unshare > /dev/null || ! command -v ip > /dev/null; then
  echo "needs root, unshare and ip (iproute2): skipped"
  exit 77
fi
if [ "${STABNET_IN_NETNS:-}" != 1 ]; then
  exec env STABNET_IN_NETNS=1 unshare --net --mount "$0" "$@"
fi
source "$(dirname "${BASH_SOURCE[0]}")/../processes.sh"
ip link set lo up
# The hosts' namespace files on a tmpfs of this mount namespace: nothing of
# them outlives the test.
mkdir -p /run/netns
mount -t tmpfs tmpfs /run/netns
# Each host's /dev/shm: a directory of a tmpfs of this mount namespace.
SHM_ROOT=$(mktemp -d)
mount -t tmpfs -o size=1g tmpfs "$SHM_ROOT"
ip link add br0 type bridge stp_state 0 forward_delay 0  # ports forward at once
ip link set br0 up

make_hosts() {
  local i=0 h
  for h in "$@"; do
    i=$((i + 1))
    ip netns add "$h"
    ip link add "v-$h" type veth peer name eth0 netns "$h"
    ip link set "v-$h" master br0 up
    ip -n "$h" link set lo up
    ip -n "$h" addr add "198.18.0.$i/24" dev eth0
    ip -n "$h" link set eth0 up
    ip -n "$h" link set eth0 multicast on
    mkdir -p "$SHM_ROOT/$h"
  done
}

on() {
  local host=$1
  shift
  ip netns exec "$host" sh -c 'mount --bind "$0" /dev/shm && exec "$@"' "$SHM_ROOT/$host" "$@"
}

on_bg() {
  local host=$1 log=$2
  shift 2
  ip netns exec "$host" sh -c 'mount --bind "$0" /dev/shm && exec "$@"' "$SHM_ROOT/$host" "$@" > "$log" 2>&1 &
  BG_PID=$!
  pids+=($BG_PID)
}
