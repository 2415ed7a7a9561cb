#!/bin/bash
# Restart integration test of forge-twin (issue 17): two real processes over udpm inside a
# private network namespace that this script makes (as twin_live_test.sh; it never sends
# multicast in the machine's own namespace).
#
#   The 673 K press log is split in the middle of its forming. lcm-logplayer plays the first
#   part into `forge-twin --checkpoint DIR`; once lcm-logger has recorded the twin's prediction
#   for the last of those samples, the twin is killed with SIGKILL (no chance to write anything
#   more). A second `forge-twin --resume DIR` must say it resumed in the stroke with its journal;
#   the second part is played into it. The predictions recorded from both processes must be
#   identical, byte for byte, to an uninterrupted in-process replay of the whole log (so the
#   predictions after the resume are within 0.1 %: they are bit-identical), and the resumed twin's
#   final counts must be the whole log's (counts carried). Then the checkpoint is refused, exit 2
#   with a message naming it, when corrupted, truncated, or read with another case file.
#
# usage: twin_restart_test.sh FORGE_TWIN FORGE_LOG_CONVERT TWIN_LIVE_CHECK CASE OTHER_CASE
#                             PRESS_CSV WORK_DIR
# Exit status: 0 pass, 1 fail, 77 skipped (no private network namespace, or no LCM tools).
set -u

if [ $# -ne 7 ]; then
  echo "usage: $0 FORGE_TWIN FORGE_LOG_CONVERT TWIN_LIVE_CHECK CASE OTHER_CASE PRESS_CSV WORK_DIR" >&2
  exit 1
fi
FORGE_TWIN=$1 CONVERT=$2 CHECK=$3 CASE=$4 OTHER_CASE=$5 CSV=$6 WORK=$7

# shellcheck source=private_multicast.sh
source "$(dirname "$0")/private_multicast.sh"
enter_private_multicast "$0" "$@"
require_tools lcm-logger lcm-logplayer ip
multicast_on_loopback

readonly URL="udpm://239.255.76.67:7667?ttl=0"
readonly PREDICTIONS="FORGE_TWIN_PREDICTION"
readonly SPLIT=300 # samples before the kill: the log's contact is at 50, its bottom at 550
rm -rf "$WORK" && mkdir -p "$WORK" || exit 1
PRESS_LOG=$WORK/press.lcmlog
RECORDED=$WORK/recorded.lcmlog
CKPT=$WORK/checkpoint
LOGGER= TWIN=
cleanup() {
  [ -n "$TWIN" ] && kill -KILL "$TWIN" 2> /dev/null
  [ -n "$LOGGER" ] && kill -INT "$LOGGER" 2> /dev/null
  wait 2> /dev/null
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$WORK"/twin*.err; do
    echo "--- $f:" >&2
    cat "$f" >&2 2> /dev/null
  done
  exit 1
}

# Starts forge-twin with "$@" and reads its stdout up to the line saying it listens (printed
# once it is subscribed); the lines before it go to $WORK/twin$N.out.
N=0
start_twin() {
  N=$((N + 1))
  rm -f "$WORK/twin.fifo" && mkfifo "$WORK/twin.fifo" || fail "mkfifo"
  "$FORGE_TWIN" --case "$CASE" --lcm-url "$URL" "$@" > "$WORK/twin.fifo" 2> "$WORK/twin$N.err" &
  TWIN=$!
  exec 3< "$WORK/twin.fifo"
  : > "$WORK/twin$N.out"
  while read -r -t 60 LINE <&3; do
    echo "$LINE" >> "$WORK/twin$N.out"
    case $LINE in *listening*) return 0 ;; esac
  done
  fail "forge-twin $N did not start"
}

"$CONVERT" "$CSV" "$PRESS_LOG" > /dev/null || fail "forge-log-convert $CSV"
"$CHECK" split "$PRESS_LOG" $SPLIT "$WORK/first.lcmlog" "$WORK/second.lcmlog" || fail "split"
EXPECTED=$("$CHECK" expect "$CASE" "$PRESS_LOG") || fail "in-process replay"
EXPECTED_FIRST=$("$CHECK" expect "$CASE" "$WORK/first.lcmlog") || fail "in-process replay"

lcm-logger --lcm-url="$URL" -f -q "$RECORDED" 2> "$WORK/logger.err" &
LOGGER=$!
"$CHECK" probe "$URL" "$RECORDED" 30 || fail "lcm-logger did not record"

start_twin --checkpoint "$CKPT"
lcm-logplayer -s 5 -l "$URL" "$WORK/first.lcmlog" > /dev/null 2>&1 || fail "lcm-logplayer"
"$CHECK" wait "$URL" "$RECORDED" "$PREDICTIONS" "$EXPECTED_FIRST" 60 ||
  fail "expected $EXPECTED_FIRST predictions before the kill"
kill -KILL "$TWIN"
wait "$TWIN" 2> /dev/null
TWIN=
exec 3<&-
echo "killed forge-twin with SIGKILL after $EXPECTED_FIRST predictions (sample $SPLIT of the stroke)"

start_twin --resume "$CKPT"
cat "$WORK/twin2.out"
grep -q "resumed from .*in a stroke, with its journal" "$WORK/twin2.out" ||
  fail "the second twin did not say it resumed in the stroke"
lcm-logplayer -s 5 -l "$URL" "$WORK/second.lcmlog" > /dev/null 2>&1 || fail "lcm-logplayer"
"$CHECK" wait "$URL" "$RECORDED" "$PREDICTIONS" "$EXPECTED" 60 ||
  fail "expected $EXPECTED predictions in all"
kill -TERM "$TWIN"
wait "$TWIN"
STATUS=$?
TWIN=
SUMMARY=$(cat <&3)
exec 3<&-
[ "$STATUS" -eq 0 ] || fail "the resumed forge-twin exited with $STATUS after SIGTERM"
kill -INT "$LOGGER"
wait "$LOGGER"
LOGGER=
echo "$SUMMARY"
# Counts carried: the resumed twin's totals are the whole log's.
ROWS=$("$CHECK" expect "$CASE" "$PRESS_LOG")
case $SUMMARY in *"accepted $ROWS;"*) ;; *) fail "the resumed twin's accepted count is not $ROWS" ;; esac
"$CHECK" compare "$CASE" "$PRESS_LOG" "$RECORDED" "$PREDICTIONS" ||
  fail "the predictions of the killed and the resumed twin differ from the uninterrupted replay"

# Refusals: exit 2 and a message naming the checkpoint and the fault.
expect_refused() { # DIR FAULT [CASE]
  local out status
  out=$("$FORGE_TWIN" --case "${3:-$CASE}" --lcm-url "$URL" --resume "$1" 2>&1)
  status=$?
  [ "$status" -eq 2 ] || fail "--resume $1: exit $status, expected 2 ($2)"
  case $out in *"$1/checkpoint"*"$2"*) echo "refused as expected: $out" ;;
  *) fail "--resume $1: message without '$2': $out" ;; esac
}
cp -r "$CKPT" "$WORK/corrupt" && printf '\xff' | dd of="$WORK/corrupt/checkpoint" bs=1 seek=100 conv=notrunc 2> /dev/null
expect_refused "$WORK/corrupt" "checksum does not match"
cp -r "$CKPT" "$WORK/truncated" && truncate -s 1000 "$WORK/truncated/checkpoint"
expect_refused "$WORK/truncated" "corrupt or truncated"
expect_refused "$CKPT" "another case file" "$OTHER_CASE"
echo "PASS"
