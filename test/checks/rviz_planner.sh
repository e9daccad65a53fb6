#!/usr/bin/env bash
# rviz check of the planner: under Xvfb, start launch/planner.launch rviz:=true, call
# /planner/plan (Table I erfinv capture, v_e = 50 mm/s), take a screenshot and count the pixels of
# the planned path's colour (rviz Path display, 0;255;0, config/erfinv_stage.rviz) and of the
# exposure window's colour (marker, 255;0;255, include/erfinv_stage/ros/plan_markers.hpp).
# Both must be visible.
#
#   test/checks/rviz_planner.sh BUILD_DIR
# Screenshot: BUILD_DIR/test_results/erfinv_stage/rviz_planner.png (+ the counts in
# rviz_planner.txt, the launch's output in rviz_planner_launch.log). Without xvfb-run / Xvfb /
# import / rviz it prints SKIPPED and exits 0. Every process it starts (Xvfb, roslaunch, master,
# nodelets, rviz) is stopped on exit, also on failure or timeout (test/checks/lib/rviz_check.sh);
# the whole check is bounded to ERFINV_RVIZ_CHECK_SECONDS (80 s).
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck disable=SC1091
source "$here/lib/rviz_check.sh"
rviz_check_init rviz_planner "${1:?usage: rviz_planner.sh BUILD_DIR}"
budget=${ERFINV_RVIZ_CHECK_SECONDS:-80}
path="00ff00:${ERFINV_RVIZ_MIN_PATH_PX:-300}"
window="ff00ff:${ERFINV_RVIZ_MIN_WINDOW_PX:-100}"

if [ "${2:-}" = "--inner" ]; then
  # ---- inside xvfb-run: DISPLAY is set ----
  erfinv_launch_start "$launch_log" planner.launch rviz:=true
  echo "$ERFINV_LAUNCH_PID" > "$3"
  for _ in $(seq 1 80); do
    rosservice list 2> /dev/null | grep -qx /planner/plan && break
    kill -0 "$ERFINV_LAUNCH_PID" 2> /dev/null || break
    sleep 0.5
  done
  if ! reply=$(timeout 20 rosservice call /planner/plan \
      "{spec: {profile: erfinv, x0: 0, xf: 120, x_eps: 60, tau: 0.5, gamma: 3, entry_speed: 50}}" 2>&1); then
    echo "FAIL: /planner/plan could not be called: $reply"; tail -20 "$launch_log"; exit 1
  fi
  if ! grep -q "success: True" <<< "$reply"; then
    echo "FAIL: /planner/plan refused the capture: $(grep -E '^message' <<< "$reply")"; exit 1
  fi
  grep -E "^message" <<< "$reply"
  # rviz renders in software (slow on a loaded VM): screenshot until both colours show up.
  if rviz_check_screenshot_until $((SECONDS + budget - 20)) "$path" "$window"; then ok=1; else ok=0; fi
  echo "$counts" | tee "$out/rviz_planner.txt"
  echo "screenshot: $shot"
  if [ $ok -ne 1 ]; then
    echo "FAIL: the path #00ff00 needs >= ${ERFINV_RVIZ_MIN_PATH_PX:-300} px, the exposure window #ff00ff >= ${ERFINV_RVIZ_MIN_WINDOW_PX:-100} px"
    tail -20 "$launch_log"
    exit 1
  fi
  echo "PASS"
  exit 0
fi

rviz_check_outer "${BASH_SOURCE[0]}" "$budget"
