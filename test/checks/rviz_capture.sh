#!/usr/bin/env bash
# rviz check of a whole capture: under Xvfb, start launch/mock_capture.launch rviz:=true with a
# small sensor, run one capture (erfinv, Table I: x0 0 .. xf 120 mm) through /coordinator/capture, take a
# screenshot and count the pixels of the planned path's colour (0;255;0) and of the executed
# path's colour (0;255;255), config/erfinv_stage.rviz. Both must be visible.
#
#   test/checks/rviz_capture.sh BUILD_DIR
# Screenshot: BUILD_DIR/test_results/erfinv_stage/rviz_capture.png (+ counts in rviz_capture.txt,
# the launch's output in rviz_capture_launch.log). Without xvfb-run / Xvfb / import / rviz it
# prints SKIPPED and exits 0. Every process it starts is stopped on exit, also on failure or
# timeout; the whole check is bounded to ~110 s.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck disable=SC1091
source "$here/lib/rviz_check.sh"
rviz_check_init rviz_capture "${1:?usage: rviz_capture.sh BUILD_DIR}"
# The paths in the 3-D view: outside the Capture Monitor panel (its curves share the colours).
rviz_check_region="--outside 181a21"
budget=${ERFINV_RVIZ_CHECK_SECONDS:-110}
planned="00ff00:${ERFINV_RVIZ_MIN_PATH_PX:-300}"
executed="00ffff:${ERFINV_RVIZ_MIN_PATH_PX:-300}:25"

if [ "${2:-}" = "--inner" ]; then
  # ---- inside xvfb-run: DISPLAY is set ----
  erfinv_launch_start "$launch_log" mock_capture.launch rviz:=true rviz_respawn:=true \
    sensor_width:=320 sensor_height:=240 scene_scale:=0.25 \
    ${ERFINV_RVIZ_CONFIG:+rviz_config:="$ERFINV_RVIZ_CONFIG"}
  echo "$ERFINV_LAUNCH_PID" > "$3"
  erfinv_wait_for_action /coordinator/capture 60 "$launch_log" || { echo "FAIL: no coordinator"; exit 1; }
  if ! timeout 60 "$build/devel/lib/erfinv_stage/erfinv_capture" --profiles erfinv \
      --x0 0 --xf 120 --x-eps 60 --timeout 50 > "$out/rviz_capture_client.log" 2>&1; then
    echo "FAIL: the capture failed:"; cat "$out/rviz_capture_client.log"; tail -30 "$launch_log"; exit 1
  fi
  tail -3 "$out/rviz_capture_client.log"
  # rviz renders in software; screenshot until both colours show up or the budget runs out.
  if rviz_check_screenshot_until $((SECONDS + 30)) "$planned" "$executed"; then ok=1; else ok=0; fi
  echo "$counts" | tee "$out/rviz_capture.txt"
  echo "screenshot: $shot"
  if [ $ok -ne 1 ]; then
    echo "FAIL: planned path #00ff00 and executed path #00ffff need >= ${ERFINV_RVIZ_MIN_PATH_PX:-300} px each"
    tail -20 "$launch_log"
    exit 1
  fi
  echo "PASS"
  exit 0
fi

rviz_check_outer "${BASH_SOURCE[0]}" "$budget"
