#!/usr/bin/env bash
# The lab firewall (config/lab_firewall.nft), tested in two network namespaces this check makes
# itself (the host's own ruleset is never touched, and is compared before and after): "lab" (the
# lab PC, a listener on every interface like roscpp's XML-RPC slave API) and "outside" (another
# PC), joined by a veth pair on 198.18.0.0/24 (the benchmarking range, no real network).
#   1. no ruleset: outside reaches the listener (so the check can see an open port);
#   2. LAB_SUBNET=127.0.0.0/8 (localhost only): outside is refused, loopback in the lab works;
#   3. LAB_SUBNET=198.18.0.0/24 (the lab subnet): outside is let in again.
# Usage: lab_firewall.sh BUILD_DIR   (exit 77 = skipped: no nft / ip, or namespaces not permitted)
set -uo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
rules=$root/config/lab_firewall.nft
py=/usr/bin/python3
command -v nft > /dev/null && command -v ip > /dev/null || { echo "skip: nft or ip missing"; exit 77; }
lab=erfinv_lab_$$ out=erfinv_out_$$ port=11311
host_rules_before=$(nft list ruleset 2> /dev/null | sha256sum)
ip netns add "$lab" 2> /dev/null || { echo "skip: cannot create network namespaces here"; exit 77; }
server=""
cleanup() {
  [ -n "$server" ] && kill "$server" 2> /dev/null
  ip netns del "$lab" 2> /dev/null
  ip netns del "$out" 2> /dev/null
}
trap cleanup EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }
ip netns add "$out"
ip link add "vl$$" netns "$lab" type veth peer name "vo$$" netns "$out"
ip -n "$lab" addr add 198.18.0.1/24 dev "vl$$"
ip -n "$out" addr add 198.18.0.2/24 dev "vo$$"
for ns in "$lab" "$out"; do ip -n "$ns" link set lo up; done
ip -n "$lab" link set "vl$$" up
ip -n "$out" link set "vo$$" up

# The listener: every interface, as roscpp's slave API binds (accepts and closes, 60 s at most).
ip netns exec "$lab" "$py" -c '
import socket, sys, time
s = socket.socket(); s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
s.bind(("0.0.0.0", int(sys.argv[1]))); s.listen(8); s.settimeout(1)
end = time.time() + 60
while time.time() < end:
    try: s.accept()[0].close()
    except socket.timeout: pass
' "$port" &
server=$!
# connect NS ADDRESS -> prints open | refused | timeout
connect() {
  ip netns exec "$1" "$py" -c '
import socket, sys
try:
    socket.create_connection((sys.argv[1], int(sys.argv[2])), timeout=3).close(); print("open")
except ConnectionRefusedError: print("refused")
except OSError: print("timeout")
' "$2" "$port"
}
for _ in $(seq 1 50); do [ "$(connect "$lab" 127.0.0.1)" = open ] && break; sleep 0.1; done
expect() {  # expect WHAT NS ADDRESS RESULT
  local got
  got=$(connect "$2" "$3")
  [ "$got" = "$4" ] && pass "$1: $got" || fail "$1: $got, expected $4"
}

expect "no ruleset, outside -> lab" "$out" 198.18.0.1 open
if ! ip netns exec "$lab" nft -D LAB_SUBNET=127.0.0.0/8 -f "$rules"; then
  fail "nft could not load $rules"
else
  expect "localhost only, outside -> lab" "$out" 198.18.0.1 refused
  expect "localhost only, lab loopback" "$lab" 127.0.0.1 open
  expect "localhost only, lab -> its own address" "$lab" 198.18.0.1 open
  ip netns exec "$lab" nft -D LAB_SUBNET=198.18.0.0/24 -f "$rules" || fail "reload failed"
  expect "lab subnet 198.18.0.0/24, outside -> lab" "$out" 198.18.0.1 open
  ip netns exec "$lab" nft delete table inet erfinv_lab || fail "the table could not be removed"
fi
[ "$(nft list ruleset 2> /dev/null | sha256sum)" = "$host_rules_before" ] &&
  pass "the host's ruleset is unchanged" || fail "the host's ruleset changed"
[ "$fails" -eq 0 ] && echo "lab_firewall: all checks passed" || echo "lab_firewall: $fails failure(s)"
exit $((fails > 0))
