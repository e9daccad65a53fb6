#!/usr/bin/env bash
# What the stack exposes (README, "Security"): with the shipped environment (scripts/env.sh:
# ROS_HOSTNAME=localhost), launch/mock_capture.launch on its own master, then `ss -ltnp` over
# every process of the launch. Every listening TCP socket must be on loopback, except the
# XML-RPC slave APIs of roscpp processes, which ROS 1 opens on all interfaces whatever ROS_IP /
# ROS_HOSTNAME say: those are identified by their port (the node's URI at the master) and
# listed, and nothing else may listen beyond loopback. The firewall (test/checks/lab_firewall.sh)
# is what keeps those from the network.
# Usage: ros_listeners.sh BUILD_DIR
set -uo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
export ERFINV_BUILD_DIR=$(cd "${1:?usage: ros_listeners.sh BUILD_DIR}" && pwd)
command -v ss > /dev/null || { echo "skip: ss (iproute2) missing"; exit 77; }
unset ROS_IP ROS_HOSTNAME ROS_MASTER_URI
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
# shellcheck disable=SC1091
source "$root/scripts/ros_stack.sh"
erfinv_isolated_master listeners
log=$ROS_LOG_DIR/mock_capture.log
erfinv_launch_start "$log" mock_capture.launch sensor_width:=160 sensor_height:=120 scene_scale:=0.2
erfinv_wait_for_action /coordinator/capture 90 "$log" || exit 1
echo "environment: ROS_HOSTNAME=${ROS_HOSTNAME:-} ROS_IP=${ROS_IP:-} ROS_MASTER_URI=$ROS_MASTER_URI"

# The launch's processes: roslaunch and all its descendants (the master among them).
pids=" $ERFINV_LAUNCH_PID "
for _ in 1 2 3; do
  for p in $pids; do for c in $(pgrep -P "$p" || true); do [[ $pids == *" $c "* ]] || pids+="$c "; done; done
done
# Slave API ports of the nodes, from the master.
slave_ports=$(/usr/bin/python3 - "$ROS_MASTER_URI" <<'PY'
import sys, xmlrpc.client
from urllib.parse import urlparse
m = xmlrpc.client.ServerProxy(sys.argv[1])
_, _, state = m.getSystemState("/ros_listeners")
nodes = {n for kind in state for _, ns in kind for n in ns}
for n in sorted(nodes):
    code, _, uri = m.lookupNode("/ros_listeners", n)
    if code == 1:
        print(urlparse(uri).port, n)
PY
)
fails=0 wide=0
while read -r _ _ _ local _ users; do
  pid=$(grep -o 'pid=[0-9]*' <<< "$users" | head -1 | cut -d= -f2)
  [[ -n $pid && $pids == *" $pid "* ]] || continue
  addr=${local%:*} port=${local##*:}
  prog=$(grep -o '(("[^"]*"' <<< "$users" | cut -d'"' -f2)
  case $addr in
    127.* | "[::1]") echo "ok: $prog (pid $pid) listens on $local (loopback)" ;;
    *)
      node=$(awk -v p="$port" '$1 == p {print $2}' <<< "$slave_ports")
      if [ -n "$node" ]; then
        echo "known: $prog (pid $pid) $node's XML-RPC slave API on $local (roscpp binds all interfaces)"
        wide=$((wide + 1))
      else
        echo "FAIL: $prog (pid $pid) listens on $local, not loopback and not a slave API"
        fails=$((fails + 1))
      fi
      ;;
  esac
done < <(ss -ltnpH)
echo "ros_listeners: $wide slave API(s) on all interfaces (firewall them), $fails unexpected listener(s)"
exit $((fails > 0))
