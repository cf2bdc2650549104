#!/bin/sh
# netns.sh: run a command inside a private network namespace that has only loopback, with
# multicast routed to lo, so that Cyclone DDS and LCM can talk to each other but never reach a
# real interface. Every process that speaks DDS or LCM in the tests (and when trying things by
# hand) runs inside it; all processes of one test must be children of the same invocation.
#
# Usage: test/cli/netns.sh CMD [ARG...]
#   e.g. sh test/cli/netns.sh sh test/cli/test_publish.sh build/bin
#        sh test/cli/netns.sh tmux          (several terminals inside one namespace)
#
# Needs unprivileged user namespaces (unshare -r) and iproute2. Inside, ARREST_NETNS=1 is set and
# CYCLONEDDS_URI (unless already set) gives Cyclone a loopback-only configuration as well.
set -eu
if [ "$#" -eq 0 ]; then
    echo "usage: netns.sh CMD [ARG...]" >&2
    exit 2
fi
if ! command -v unshare >/dev/null 2>&1 || ! command -v ip >/dev/null 2>&1; then
    echo "netns.sh: needs unshare (util-linux) and ip (iproute2)" >&2
    exit 1
fi
if ! unshare -rn true 2>/dev/null; then
    echo "netns.sh: cannot create a private network namespace (unshare -rn failed): unprivileged" \
         "user namespaces may be disabled (sysctl kernel.unprivileged_userns_clone, or the" \
         "container's seccomp profile). DDS/LCM tests must not run outside one." >&2
    exit 1
fi
exec unshare -rn sh -c '
    set -e
    ip link set lo up
    ip link set lo multicast on
    ip route add 224.0.0.0/4 dev lo
    # refuse to run if anything but loopback is visible (the unshare did not isolate us)
    others=$(ip -o link show | awk -F": " "{ print \$2 }" | grep -v "^lo$" || true)
    if [ -n "$others" ]; then
        echo "netns.sh: interfaces other than lo are visible ($others): not isolated" >&2
        exit 1
    fi
    export ARREST_NETNS=1
    if [ -z "${CYCLONEDDS_URI:-}" ]; then
        lo_only="<Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
        CYCLONEDDS_URI="<CycloneDDS><Domain Id=\"any\"><General>$lo_only</General></Domain></CycloneDDS>"
        export CYCLONEDDS_URI
    fi
    exec "$@"
' netns "$@"
