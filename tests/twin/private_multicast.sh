# Sourced by the live tests that multicast (twin_live_test.sh, twin_restart_test.sh,
# twin_flood_test.sh): they never send multicast in the machine's own network namespace
# (../shared/BUILD-NOTES.md, "LCM transports in tests").
#
#   enter_private_multicast "$0" "$@"   re-executes the calling script inside a private network
#                                       namespace (unshare --net) unless it is in one already;
#   require_tools TOOL...               exit 77 (skipped) when a tool is missing;
#   multicast_on_loopback               brings lo up with a multicast route.
readonly SKIP=77

# Interfaces other than lo in this namespace (none in a fresh private one).
other_interfaces() {
  tail -n +3 /proc/self/net/dev | cut -d: -f1 | tr -d ' ' | grep -vx lo
}

enter_private_multicast() {
  [ -z "$(other_interfaces)" ] && return 0
  if [ "${TWIN_LIVE_IN_NETNS:-}" = 1 ]; then
    echo "FAIL: still in a namespace with other interfaces than lo; refusing to multicast" >&2
    exit 1
  fi
  if ! unshare --net true 2> /dev/null; then
    echo "SKIP: cannot make a private network namespace (unshare --net)" >&2
    exit $SKIP
  fi
  TWIN_LIVE_IN_NETNS=1 exec unshare --net -- "$@"
}

require_tools() {
  for tool in "$@"; do
    if ! command -v "$tool" > /dev/null; then
      echo "SKIP: $tool not found" >&2
      exit $SKIP
    fi
  done
}

multicast_on_loopback() {
  ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo || {
    echo "FAIL: could not set up multicast on lo in the private namespace" >&2
    exit 1
  }
}
