# Network namespaces as hosts, for the multi-host tests (sourced): a "switch" namespace with a
# bridge, and hosts joined to it by veth pairs created inside the namespaces (nothing in the
# root namespace). Namespaces made here are in netns_made, for netns_delete_all.
netns_made=()
netns_ports=0
# netns_require: exits 77 (ctest: skipped), saying why, unless this runs as root with iproute2
# and fast-discovery-server and can make a network namespace.
netns_require() {
  local why="" probe="srmtprobe$$"
  if [[ $(id -u) -ne 0 ]]; then why="needs root (ip netns)"
  elif ! command -v ip > /dev/null; then why="no iproute2"
  elif ! command -v fast-discovery-server > /dev/null; then why="no fast-discovery-server (fastdds-tools)"
  elif ! ip netns add "$probe" 2> /dev/null; then why="cannot create network namespaces"
  else ip netns del "$probe"
  fi
  [[ -z $why ]] || { echo "SKIPPED: $why"; exit 77; }
}
# netns_switch NS: the switch namespace with bridge br0.
netns_switch() {
  [[ ! -e "/run/netns/$1" ]] || { echo "netns_hosts: namespace $1 exists already" >&2; return 1; }
  ip netns add "$1"
  netns_made+=("$1")
  ip -n "$1" link add br0 type bridge
  ip -n "$1" link set br0 up
  ip -n "$1" link set lo up
}
# netns_join SWITCH NS ADDRESS: a new namespace NS with eth0 = ADDRESS/24 on the switch's
# bridge (an NS that exists already, left by someone else, is an error).
netns_join() {
  local sw=$1 ns=$2 addr=$3 port="p$netns_ports"
  netns_ports=$((netns_ports + 1))
  [[ ! -e "/run/netns/$ns" ]] || { echo "netns_hosts: namespace $ns exists already" >&2; return 1; }
  ip netns add "$ns"
  netns_made+=("$ns")
  ip -n "$ns" link add eth0 type veth peer name "$port" netns "$sw"
  ip -n "$sw" link set "$port" master br0 up
  ip -n "$ns" addr add "$addr/24" dev eth0
  ip -n "$ns" link set eth0 up
  ip -n "$ns" link set lo up
  # Multicast out of eth0 (hosts have no default route here).
  ip -n "$ns" route add 224.0.0.0/4 dev eth0
}
# netns_delete_all: whatever still runs in the namespaces ends (TERM, then KILL), then they go.
netns_delete_all() {
  local ns p
  for ns in "${netns_made[@]}"; do
    for p in $(ip netns pids "$ns" 2> /dev/null); do kill -TERM "$p" 2> /dev/null || true; done
  done
  sleep 1
  for ns in "${netns_made[@]}"; do
    for p in $(ip netns pids "$ns" 2> /dev/null); do kill -KILL "$p" 2> /dev/null || true; done
    ip netns del "$ns" 2> /dev/null || true
  done
}
