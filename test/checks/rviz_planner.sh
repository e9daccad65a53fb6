#!/usr/bin/env bash
# rviz check of the planner: under Xvfb, start launch/planner.launch with rviz, call
# /planner/plan, take a screenshot and count the pixels of the planned path's colour (rviz Path
# display, 0;255;0) and of the exposure window's colour (marker, 255;0;255). Both must be visible.
#
#   test/checks/rviz_planner.sh BUILD_DIR
# Screenshot: BUILD_DIR/test_results/erfinv_stage/rviz_planner.png (+ the counts in
# rviz_planner.txt). Without xvfb-run / Xvfb / import / rviz it prints SKIPPED and exits 0.
# Every process it starts (Xvfb, roslaunch, rosmaster, nodelets, rviz) is stopped on exit, also
# on failure or timeout (test/checks/lib/rviz_check.sh); the whole check is bounded to ~80 s.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck disable=SC1091
source "$here/lib/rviz_check.sh"
rviz_check_init rviz_planner "${1:?usage: rviz_planner.sh BUILD_DIR}"
# The paths in the 3-D view: outside the Capture Monitor panel (its curves share the colours).
rviz_check_region="--outside 181a21"
budget=${ERFINV_RVIZ_CHECK_SECONDS:-80}
min_path_px=${ERFINV_RVIZ_MIN_PATH_PX:-300}
min_window_px=${ERFINV_RVIZ_MIN_WINDOW_PX:-100}

if [ "${2:-}" = "--inner" ]; then
  # ---- inside xvfb-run: DISPLAY is set ----
  erfinv_launch_start "$launch_log" planner.launch rviz:=true rviz_respawn:=true
  echo "$ERFINV_LAUNCH_PID" > "$3"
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
  if rviz_check_screenshot_until $((SECONDS + budget - 25)) 00ff00:"$min_path_px" ff00ff:"$min_window_px"; then
    ok=1
  else
    ok=0
  fi
  echo "$counts" | tee "$out/rviz_planner.txt"
  echo "screenshot: $shot"
  if [ $ok -ne 1 ]; then
    echo "FAIL: path colour #00ff00 needs >= $min_path_px px, exposure window #ff00ff needs >= $min_window_px px"
    tail -20 "$launch_log"
    exit 1
  fi
  echo "PASS"
  exit 0
fi

rviz_check_outer "${BASH_SOURCE[0]}" "$budget"
