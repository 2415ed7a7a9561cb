#!/bin/bash
# Live integration test of forge-twin with the real LCM tools (issue 6), inside a private network
# namespace that this script makes (../shared/BUILD-NOTES.md, "LCM transports in tests"): it never
# sends multicast in the machine's own namespace.
#
#   lcm-logplayer plays an LCM log of the 673 K press test (made by forge-log-convert) into
#   forge-twin over udpm; lcm-logger records the twin's messages; the recorded predictions must
#   be identical, byte for byte, to an in-process replay of the same log; SIGTERM must end the
#   twin with exit status 0 after a final STOPPED status.
#
# usage: twin_live_test.sh FORGE_TWIN FORGE_LOG_CONVERT TWIN_LIVE_CHECK CASE PRESS_CSV WORK_DIR
# Exit status: 0 pass, 1 fail, 77 skipped (no private network namespace, or no LCM tools).
set -u

if [ $# -ne 6 ]; then
  echo "usage: $0 FORGE_TWIN FORGE_LOG_CONVERT TWIN_LIVE_CHECK CASE PRESS_CSV WORK_DIR" >&2
  exit 1
fi
FORGE_TWIN=$1 CONVERT=$2 CHECK=$3 CASE=$4 CSV=$5 WORK=$6

# shellcheck source=private_multicast.sh
source "$(dirname "$0")/private_multicast.sh"
enter_private_multicast "$0" "$@"
require_tools lcm-logger lcm-logplayer ip
multicast_on_loopback

readonly URL="udpm://239.255.76.67:7667?ttl=0"
readonly PREFIX="FORGE_"
rm -rf "$WORK" && mkdir -p "$WORK" || exit 1
PRESS_LOG=$WORK/press.lcmlog
RECORDED=$WORK/recorded.lcmlog
LOGGER= TWIN=
cleanup() {
  [ -n "$TWIN" ] && kill "$TWIN" 2> /dev/null
  [ -n "$LOGGER" ] && kill -INT "$LOGGER" 2> /dev/null
  wait 2> /dev/null
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  echo "--- forge-twin stderr:" >&2
  cat "$WORK/twin.err" >&2 2> /dev/null
  exit 1
}

"$CONVERT" "$CSV" "$PRESS_LOG" > /dev/null || fail "forge-log-convert $CSV"
EXPECTED=$("$CHECK" expect "$CASE" "$PRESS_LOG") || fail "in-process replay"

lcm-logger --lcm-url="$URL" -f -q "$RECORDED" 2> "$WORK/logger.err" &
LOGGER=$!
"$CHECK" probe "$URL" "$RECORDED" 30 || fail "lcm-logger did not record"

# The twin's stdout through a FIFO: its first line (printed once it is subscribed) is read
# blocking, so the player starts only when the twin listens.
mkfifo "$WORK/twin.fifo" || fail "mkfifo"
"$FORGE_TWIN" --case "$CASE" --lcm-url "$URL" --channel-prefix "$PREFIX" \
  > "$WORK/twin.fifo" 2> "$WORK/twin.err" &
TWIN=$!
exec 3< "$WORK/twin.fifo"
read -r -t 60 BANNER <&3 || fail "forge-twin did not start"
case $BANNER in *listening*) ;; *) fail "unexpected first line: $BANNER" ;; esac

lcm-logplayer -s 5 -l "$URL" "$PRESS_LOG" > /dev/null 2>&1 || fail "lcm-logplayer"
if ! "$CHECK" wait "$URL" "$RECORDED" "${PREFIX}TWIN_PREDICTION" "$EXPECTED" 60; then
  # What the twin received and did, for the report (its summary comes with the SIGTERM).
  kill -TERM "$TWIN" && wait "$TWIN"
  TWIN=
  echo "--- forge-twin stdout:" >&2
  timeout 5 cat <&3 >&2
  echo "--- lcm-logger stderr:" >&2
  cat "$WORK/logger.err" >&2
  fail "expected $EXPECTED predictions"
fi

kill -TERM "$TWIN"
wait "$TWIN"
STATUS=$?
TWIN=
SUMMARY=$(cat <&3)
[ "$STATUS" -eq 0 ] || fail "forge-twin exited with $STATUS after SIGTERM"
"$CHECK" wait-stopped "$URL" "$RECORDED" "${PREFIX}TWIN_STATUS" 30 || fail "no STOPPED status recorded"
kill -INT "$LOGGER"
wait "$LOGGER"
LOGGER=

echo "$SUMMARY"
"$CHECK" compare "$CASE" "$PRESS_LOG" "$RECORDED" "${PREFIX}TWIN_PREDICTION" ||
  fail "live predictions differ from the in-process replay"
echo "PASS"
