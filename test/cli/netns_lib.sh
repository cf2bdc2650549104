# netns_lib.sh: sourced by the scripts whose processes speak DDS or LCM, and by the ones that
# only need their tools checked. POSIX sh. Set NETNS_DIR to the folder of netns.sh first:
#   NETNS_DIR=$ROOT/test/cli; . "$NETNS_DIR/netns_lib.sh"
#
#   netns_enter NAME SCRIPT [ARG...]   outside the private namespace: re-execute SCRIPT ARG...
#                                      through netns.sh (never returns); inside: refuse to go on
#                                      (exit 1) if an interface other than lo is visible
#   need_tools NAME HINT PATH...       exit 1 with "NAME: PATH not built (HINT)" for the first
#                                      PATH that is not an executable file
#   stop_listener PID                  give a listener 3 s to reach its count, then SIGINT (it
#                                      reports what it received and lost); its exit status
netns_enter() {
    _ne_name=$1
    shift
    if [ "${ARREST_NETNS:-}" != 1 ]; then
        exec sh "${NETNS_DIR:?netns_lib.sh: set NETNS_DIR}/netns.sh" sh "$@"
    fi
    _ne_others=$(ip -o link show | awk -F': ' '{ print $2 }' | grep -v '^lo$')
    if [ -n "$_ne_others" ]; then
        echo "$_ne_name: refusing to run: interfaces other than lo are visible: $_ne_others" >&2
        exit 1
    fi
}

need_tools() {
    _nt_name=$1
    _nt_hint=$2
    shift 2
    for _nt_b in "$@"; do
        if [ ! -x "$_nt_b" ]; then
            echo "$_nt_name: $_nt_b not built${_nt_hint:+ ($_nt_hint)}" >&2
            exit 1
        fi
    done
}

stop_listener() {
    _sl_i=0
    while kill -0 "$1" 2>/dev/null && [ $_sl_i -lt 30 ]; do
        sleep 0.1
        _sl_i=$((_sl_i + 1))
    done
    kill -INT "$1" 2>/dev/null
    wait "$1"
}
