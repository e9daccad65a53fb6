#!/usr/bin/env bash
# rviz check of the planner: under Xvfb, start launch/planner.launch with rviz, call
# /planner/plan, take a screenshot and count the pixels of the planned path's colour (rviz Path
# display, 0;255;0) and of the exposure window's colour (marker, 255;0;255). Both must be visible.
#
#   test/checks/rviz_planner.sh BUILD_DIR
# Screenshot: BUILD_DIR/test_results/erfinv_stage/rviz_planner.png (+ the counts in
# rviz_planner.txt). Without xvfb-run / Xvfb / import / rviz it prints SKIPPED and exits 0.
# Every process it starts (Xvfb, roslaunch, rosmaster, nodelets, rviz) is stopped on exit, also
# on failure or timeout; the whole check is bounded to ~80 s.
set -uo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:?usage: rviz_planner.sh BUILD_DIR}" && pwd)
out="$build/test_results/erfinv_stage"
mkdir -p "$out"
shot="$out/rviz_planner.png"
budget=${ERFINV_RVIZ_CHECK_SECONDS:-80}
min_path_px=${ERFINV_RVIZ_MIN_PATH_PX:-300}
min_window_px=${ERFINV_RVIZ_MIN_WINDOW_PX:-100}

for tool in xvfb-run Xvfb import rviz roslaunch; do
  if ! command -v "$tool" > /dev/null 2>&1 && ! [ -x "/usr/bin/$tool" ]; then
    echo "SKIPPED: rviz check needs '$tool' (Debian: xvfb, imagemagick, rviz; scripts/setup installs them)"
    exit 0
  fi
done

# The ROS environment of this build, a free master port and a log dir of this run only.
export ERFINV_BUILD_DIR="$build"
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
if [ -z "${ERFINV_RVIZ_PORT:-}" ]; then  # the outer run picks them; the inner one inherits them
  ERFINV_RVIZ_PORT=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("localhost",0)); print(s.getsockname()[1])')
  export ERFINV_RVIZ_PORT
  export ERFINV_RVIZ_LOG_DIR="$ROS_HOME/log/rviz_check_$$_$ERFINV_RVIZ_PORT"
fi
port=$ERFINV_RVIZ_PORT
export ROS_MASTER_URI="http://localhost:$port"
export ROS_LOG_DIR="$ERFINV_RVIZ_LOG_DIR"
mkdir -p "$ROS_LOG_DIR"
export LIBGL_ALWAYS_SOFTWARE=1
launch_log="$out/rviz_planner_launch.log"

if [ "${2:-}" = "--inner" ]; then
  # ---- inside xvfb-run: DISPLAY is set ----
  launch_pid=""
  stop_launch() {
    if [ -n "$launch_pid" ] && kill -0 "$launch_pid" 2> /dev/null; then
      kill -INT "$launch_pid" 2> /dev/null
      for _ in $(seq 1 30); do kill -0 "$launch_pid" 2> /dev/null || break; sleep 0.5; done
      kill -KILL "$launch_pid" 2> /dev/null
    fi
  }
  trap stop_launch EXIT
  roslaunch -p "$port" erfinv_stage planner.launch rviz:=true > "$launch_log" 2>&1 &
  launch_pid=$!
  echo "$launch_pid" > "$3"
  # The planner's service, then one plan (the Table I erfinv capture at v_e = 50 mm/s).
  for _ in $(seq 1 60); do
    rosservice list 2> /dev/null | grep -qx /planner/plan && break
    sleep 0.5
  done
  if ! reply=$(timeout 15 rosservice call /planner/plan \
      "{spec: {profile: erfinv, x0: 0, xf: 120, x_eps: 60, tau: 0.5, gamma: 3, entry_speed: 50}}" 2>&1); then
    echo "FAIL: /planner/plan could not be called: $reply"; tail -20 "$launch_log"; exit 1
  fi
  if ! grep -q "success: True" <<< "$reply"; then
    echo "FAIL: /planner/plan refused the capture: $reply"; exit 1
  fi
  echo "$reply" | grep -E "^message"
  # rviz renders in software; screenshot until both colours show up or the budget runs out.
  deadline=$((SECONDS + budget - 25))
  while :; do
    import -window root "$shot" 2> /dev/null
    if [ -s "$shot" ]; then
      counts=$(/usr/bin/python3 "$here/count_colours.py" "$shot" 00ff00 ff00ff)
      read -r path_px window_px <<< "$counts"
      if [ "${path_px:-0}" -ge "$min_path_px" ] && [ "${window_px:-0}" -ge "$min_window_px" ]; then
        break
      fi
    fi
    [ -n "${ERFINV_RVIZ_DEBUG:-}" ] && echo "t=$SECONDS DISPLAY=$DISPLAY windows=$(xwininfo -root -children 2>&1 | grep -c 0x) counts=${counts:-}"
    [ $SECONDS -ge $deadline ] && break
    sleep 2
  done
  echo "path_px=${path_px:-0} window_px=${window_px:-0}" | tee "$out/rviz_planner.txt"
  echo "screenshot: $shot"
  if [ "${path_px:-0}" -lt "$min_path_px" ] || [ "${window_px:-0}" -lt "$min_window_px" ]; then
    echo "FAIL: path colour #00ff00 needs >= $min_path_px px (got ${path_px:-0}), exposure window #ff00ff needs >= $min_window_px px (got ${window_px:-0})"
    tail -20 "$launch_log"
    exit 1
  fi
  echo "PASS"
  exit 0
fi

# ---- outside: run the inner part in its own process group under xvfb-run, and clean up ----
work=$(mktemp -d)
pidfile="$work/roslaunch.pid"
cleanup() {
  # roslaunch stops its nodes (each in its own session) on SIGINT; then the group (xvfb-run,
  # Xvfb, the inner shell); then anything left that logs into this run's log dir.
  if [ -s "$pidfile" ]; then
    lp=$(cat "$pidfile")
    if kill -0 "$lp" 2> /dev/null; then
      kill -INT "$lp" 2> /dev/null
      for _ in $(seq 1 30); do kill -0 "$lp" 2> /dev/null || break; sleep 0.5; done
    fi
  fi
  [ -n "${group:-}" ] && kill -TERM -- "-$group" 2> /dev/null
  sleep 0.5
  [ -n "${group:-}" ] && kill -KILL -- "-$group" 2> /dev/null
  for p in $(pgrep -f -- "$ROS_LOG_DIR" 2> /dev/null); do
    [ "$p" != "$$" ] && kill -KILL "$p" 2> /dev/null
  done
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

start=$SECONDS
setsid xvfb-run -a -s "-screen 0 1280x800x24" bash "${BASH_SOURCE[0]}" "$build" --inner "$pidfile" &
group=$!
rc=124
while kill -0 "$group" 2> /dev/null; do
  if [ $((SECONDS - start)) -ge "$budget" ]; then
    echo "FAIL: rviz check did not finish within ${budget} s"
    break
  fi
  sleep 0.5
done
if ! kill -0 "$group" 2> /dev/null; then
  wait "$group"
  rc=$?
fi
echo "rviz check finished in $((SECONDS - start)) s (exit $rc)"
exit $rc
