#!/bin/bash
# Flood test of forge-twin (issue 17): the measurement channel at 10x the nominal rate for 30 s,
# over udpm inside a private network namespace that this script makes (as twin_live_test.sh).
#
#   `twin_live_check flood` publishes the 673 K test's strokes at RATE Hz (press time = wall
#   time) for 30 s, then 1 s at RATE / 10; forge-twin (the case given: the README's twin case,
#   implicit with heat at 16 across) takes what it can. LCM's subscription queue is bounded
#   (1000 messages, twin/twin_node.cpp) and discards the rest; the twin counts them by the
#   sequence numbers it never received (lcmt_twin_timing.measurements_lost). Checks: the twin
#   stays live (a timing message every wall-clock second of the flood, a final status on
#   SIGTERM), every message sent is either received or counted lost, and its resident memory at
#   the end of the flood is within 1 % of that 10 s into it.
#
# PRESS_PERIOD_S (optional): the utime step of the flood (default 1 / RATE_HZ, press time = wall
# time: a DAQ sending 10x as often; 0.01 at 1000 Hz: a 100 Hz press's backlog arriving 10x fast,
# 10 s of press time per wall-clock second, more than the twin computes, so the queue drops).
#
# usage: twin_flood_test.sh FORGE_TWIN TWIN_LIVE_CHECK CASE RATE_HZ WORK_DIR [PRESS_PERIOD_S]
# Exit status: 0 pass, 1 fail, 77 skipped (no private network namespace, or no LCM tools).
set -u

if [ $# -ne 5 ] && [ $# -ne 6 ]; then
  echo "usage: $0 FORGE_TWIN TWIN_LIVE_CHECK CASE RATE_HZ WORK_DIR [PRESS_PERIOD_S]" >&2
  exit 1
fi
FORGE_TWIN=$1 CHECK=$2 CASE=$3 RATE=$4 WORK=$5 PRESS_PERIOD=${6:-0}
readonly DURATION=30

# shellcheck source=private_multicast.sh
source "$(dirname "$0")/private_multicast.sh"
enter_private_multicast "$0" "$@"
require_tools lcm-logger ip
multicast_on_loopback

readonly URL="udpm://239.255.76.67:7667?ttl=0"
rm -rf "$WORK" && mkdir -p "$WORK" || exit 1
RECORDED=$WORK/recorded.lcmlog
LOGGER= TWIN=
cleanup() {
  [ -n "$TWIN" ] && kill -KILL "$TWIN" 2> /dev/null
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
rss_kb() { awk '/^VmRSS/ {print $2}' "/proc/$1/status"; }

# The twin's own channels only (the flood itself is not recorded).
lcm-logger --lcm-url="$URL" -c 'FORGE_TWIN_.*|TWIN_LIVE_PROBE' -f -q "$RECORDED" 2> "$WORK/logger.err" &
LOGGER=$!
"$CHECK" probe "$URL" "$RECORDED" 30 || fail "lcm-logger did not record"

mkfifo "$WORK/twin.fifo" || fail "mkfifo"
"$FORGE_TWIN" --case "$CASE" --lcm-url "$URL" > "$WORK/twin.fifo" 2> "$WORK/twin.err" &
TWIN=$!
exec 3< "$WORK/twin.fifo"
read -r -t 120 BANNER <&3 || fail "forge-twin did not start"
case $BANNER in *listening*) ;; *) fail "unexpected first line: $BANNER" ;; esac
RSS_START=$(rss_kb "$TWIN")

"$CHECK" flood "$URL" FORGE_PRESS_MEASUREMENT "$RATE" $DURATION "$PRESS_PERIOD" > "$WORK/flood.out" &
FLOOD=$!
sleep 10
RSS_10S=$(rss_kb "$TWIN")
sleep $((DURATION - 11))
RSS_END=$(rss_kb "$TWIN")
wait $FLOOD || fail "the flood sender failed"
SENT_LINE=$(cat "$WORK/flood.out")
SENT=${SENT_LINE#sent }
SENT=${SENT%% *}
# The twin works off its queue (at most 1000 messages), then stops on SIGTERM.
"$CHECK" wait-idle "$URL" "$RECORDED" FORGE_TWIN_TIMING 120 || fail "the twin never became idle"
kill -TERM "$TWIN"
wait "$TWIN"
STATUS=$?
TWIN=
SUMMARY=$(cat <&3)
[ "$STATUS" -eq 0 ] || fail "forge-twin exited with $STATUS after SIGTERM"
"$CHECK" wait-stopped "$URL" "$RECORDED" FORGE_TWIN_STATUS 30 || fail "no STOPPED status recorded"
kill -INT "$LOGGER"
wait "$LOGGER"
LOGGER=

echo "$SENT_LINE"
echo "$SUMMARY"
TIMING=$("$CHECK" timing "$RECORDED" FORGE_TWIN_TIMING) || fail "no timing message recorded"
echo "$TIMING"
RECEIVED=$(echo "$SUMMARY" | sed -n 's/.*stopped after \([0-9]*\) messages.*/\1/p')
LOST=$(echo "$SUMMARY" | sed -n 's/.*never received) \([0-9]*\).*/\1/p')
TIMINGS=$(echo "$TIMING" | sed -n 's/timing messages \([0-9]*\),.*/\1/p')
echo "rate $RATE Hz for $DURATION s: sent $SENT, received $RECEIVED, lost (dropped) $LOST;" \
  "VmRSS $RSS_START kB at start, $RSS_10S kB at 10 s, $RSS_END kB at $((DURATION - 1)) s"
[ "$((RECEIVED + LOST))" -eq "$SENT" ] || fail "received $RECEIVED + lost $LOST != sent $SENT"
[ "$TIMINGS" -ge $((DURATION - 2)) ] || fail "only $TIMINGS timing messages: the twin was not live"
awk -v a="$RSS_10S" -v b="$RSS_END" 'BEGIN { d = (b - a) / a; exit !(d < 0.01 && d > -0.01) }' ||
  fail "resident memory moved by more than 1 % ($RSS_10S -> $RSS_END kB)"
echo "PASS"
