#!/usr/bin/env bash
# Loopback: LCM fragment reassembly cannot grow rspd. 2,000 crafted udpm
# fragments (rsp_test_send_fragments, 60,000 bytes each) claim one 200 MB
# message on RSP_GAIT_REQUEST and never complete it; liblcm would allocate
# the claimed size and keep what arrives (120 MB) until another fragmented
# message evicts it. rspd's kernel filter on its LCM socket drops every
# fragment of a message larger than it accepts on any channel: its resident
# memory grows by less than 8 MiB, its peak (VmHWM) by less than 8 MiB, and
# it still answers a request afterwards.
set -euo pipefail
source "$2/test/loopback/common.sh"
lb_init "$@"
FRAG="$BUILD/test/rsp_test_send_fragments"
BOUND_KB=8192
lb_daemon
# ready: a request answered (the LCM thread and liblcm's receive thread run)
"$RAW" --timeout 30 id=1 gait=1 cycles=0 distance=0 vmax=1 > "$LOG/raw1.out" 2>&1 || lb_fail "no answer from rspd"
kb() { awk -v k="$1:" '$1 == k { print $2 }' "/proc/$RSPD_PID/status"; }
rss0=$(kb VmRSS); hwm0=$(kb VmHWM)
"$FRAG" --fragments 2000 --bytes 60000 --claim 200000000 > "$LOG/frag.out" 2>&1 || lb_fail "sender: $(cat "$LOG/frag.out")"
# the fragments are behind this request in the socket: once it is answered
# they have been handled
"$RAW" --timeout 30 id=2 gait=1 cycles=0 distance=0 vmax=1 > "$LOG/raw2.out" 2>&1 || lb_fail "no answer after the fragments"
rss1=$(kb VmRSS); hwm1=$(kb VmHWM)
echo "rspd VmRSS ${rss0} -> ${rss1} kB, VmHWM ${hwm0} -> ${hwm1} kB under $(cat "$LOG/frag.out")"
[ $((rss1 - rss0)) -lt $BOUND_KB ] || lb_fail "RSS grew by $((rss1 - rss0)) kB (bound $BOUND_KB kB)"
[ $((hwm1 - hwm0)) -lt $BOUND_KB ] || lb_fail "VmHWM grew by $((hwm1 - hwm0)) kB (bound $BOUND_KB kB)"
grep -q '"event": "lcm_filter".*"sockets": [1-9]' "$LOG/requests.jsonl" || lb_fail "no lcm_filter record"
kill -TERM "$RSPD_PID"; wait "$RSPD_PID" || lb_fail "rspd exited $? on SIGTERM"
echo "PASS: fragments loopback"
