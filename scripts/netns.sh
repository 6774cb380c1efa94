# Private network namespaces for LCM UDP multicast (DEVELOPERS.md, "Networking"):
# loopback only, multicast on lo, the 224.0.0.0/4 route on lo; with ttl=0 in the
# LCM URL nothing leaves the namespace. Sourced by the demo and the test scripts:
#   . scripts/netns.sh
#   netns_available || { echo "SKIP: $NETNS_WHY"; exit 77; }
#   netns_create "cplslam-x-$$" || ...      # then: ip netns exec NAME CMD ...
#   netns_delete "cplslam-x-$$"             # in the caller's EXIT trap

# The URL the scripts use inside a namespace: 4 MiB socket receive buffers (capped
# by net.core.rmem_max), as cplslamd's default URL.
NETNS_URL='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'
NETNS_WHY=""

# True if this process may create network namespaces (root, iproute2 with netns);
# otherwise false with the reason in NETNS_WHY.
netns_available() {
  if [ "$(id -u)" -ne 0 ]; then
    NETNS_WHY="needs root to create a network namespace"
    return 1
  fi
  if ! command -v ip >/dev/null 2>&1 || ! ip netns list >/dev/null 2>&1; then
    NETNS_WHY="'ip netns' is not available"
    return 1
  fi
  return 0
}

# Creates namespace $1 with loopback multicast. False (nothing left behind) if
# it cannot be created or set up, with the reason in NETNS_WHY.
netns_create() {
  if ! ip netns add "$1" 2>/dev/null; then
    NETNS_WHY="cannot create network namespace $1"
    return 1
  fi
  if ! ip netns exec "$1" ip link set lo up multicast on ||
     ! ip netns exec "$1" ip route add 224.0.0.0/4 dev lo; then
    ip netns delete "$1" 2>/dev/null || true
    NETNS_WHY="cannot set up loopback multicast in network namespace $1"
    return 1
  fi
  return 0
}

# Deletes namespace $1 if it exists (for EXIT traps: never fails).
netns_delete() {
  if [ -n "${1:-}" ]; then ip netns delete "$1" 2>/dev/null || true; fi
  return 0
}
