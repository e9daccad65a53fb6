# Sourced (after scripts/env.sh) by scripts/demo and the rviz checks: run one roslaunch of this
# package on its own ROS master (a free port) with logs in the build tree, and stop it and every
# node it started, by process id, whatever way the caller exits.
#
#   source scripts/env.sh; source scripts/ros_stack.sh
#   erfinv_isolated_master             # ROS_MASTER_URI on a free port, ROS_LOG_DIR of this run
#   erfinv_launch_start LOG mock_capture.launch rviz:=true ...
#   erfinv_wait_for_action /coordinator/capture 60 || exit 1
#   ...                                # talk to the stack
#   erfinv_launch_stop                 # also run from the EXIT trap erfinv_launch_start sets

erfinv_free_port() {
  /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("localhost",0)); print(s.getsockname()[1])'
}

# A master of our own: ROS_MASTER_URI on a free port (unless ERFINV_ROS_PORT is set), logs in
# $ROS_HOME/log/<tag>_<pid>_<port>.
erfinv_isolated_master() {
  local tag=${1:-run}
  ERFINV_ROS_PORT=${ERFINV_ROS_PORT:-$(erfinv_free_port)}
  export ERFINV_ROS_PORT
  export ROS_MASTER_URI="http://localhost:$ERFINV_ROS_PORT"
  export ROS_LOG_DIR="${ERFINV_ROS_LOG_DIR:-$ROS_HOME/log/${tag}_$$_$ERFINV_ROS_PORT}"
  mkdir -p "$ROS_LOG_DIR"
}

ERFINV_LAUNCH_PID=""

# roslaunch -p PORT erfinv_stage FILE ARGS... in the background, output into LOG.
erfinv_launch_start() {
  local log=$1
  shift
  roslaunch -p "$ERFINV_ROS_PORT" erfinv_stage "$@" > "$log" 2>&1 &
  ERFINV_LAUNCH_PID=$!
  trap erfinv_launch_stop EXIT
  trap 'exit 130' INT TERM  # so that Ctrl-C / kill also run the EXIT trap
}

# roslaunch stops its nodes on SIGINT; the nodes run in sessions of their own, so remember
# them (roslaunch's children, the master among them) and kill what is left after the grace time.
# Stops the launch of erfinv_launch_start, or the roslaunch of process id $1.
erfinv_launch_stop() {
  local pid=${1:-$ERFINV_LAUNCH_PID}
  [ -n "$pid" ] || return 0
  [ -z "${1:-}" ] && ERFINV_LAUNCH_PID=""
  kill -0 "$pid" 2> /dev/null || return 0
  local children
  children=$(pgrep -P "$pid" 2> /dev/null | tr '\n' ' ' || true)
  # (|| true: callers may run under set -e, and a process may be gone already)
  kill -INT "$pid" 2> /dev/null || true
  local _ c
  for _ in $(seq 1 40); do kill -0 "$pid" 2> /dev/null || break; sleep 0.25; done
  kill -KILL "$pid" 2> /dev/null || true
  for c in $children; do kill -KILL "$c" 2> /dev/null || true; done
  wait "$pid" 2> /dev/null || true
  return 0
}

# Waits until the action server NAME (e.g. /coordinator/capture) is up, at most TIMEOUT s, and
# the launch is still alive. Non-zero (with the launch log's tail) when not.
erfinv_wait_for_action() {
  local name=$1 timeout=${2:-60} log=${3:-}
  local deadline=$((SECONDS + timeout))
  while [ $SECONDS -lt $deadline ]; do
    if [ -n "$ERFINV_LAUNCH_PID" ] && ! kill -0 "$ERFINV_LAUNCH_PID" 2> /dev/null; then
      echo "the launch ended before $name came up" >&2
      [ -n "$log" ] && tail -30 "$log" >&2
      return 1
    fi
    # (grep reads all: with -q, an early exit could fail rostopic with SIGPIPE under pipefail)
    rostopic list 2> /dev/null | grep -x "$name/status" > /dev/null && return 0
    sleep 0.5
  done
  echo "$name did not come up within $timeout s" >&2
  [ -n "$log" ] && tail -30 "$log" >&2
  return 1
}
