#!/usr/bin/env bash
# rviz check of the Capture Monitor panel (erfinv_stage/CaptureMonitorPanel, docked in
# config/erfinv_stage.rviz): under Xvfb, start launch/mock_capture.launch rviz:=true, run one
# capture (erfinv, Table I: x0 0 .. xf 120 mm, 20 ms lag) with erfinv_capture --plots, take a screenshot
# and count, inside the panel (the box of its background #181a21), the pixels of each curve
# colour: planned 00ff00, executed 00ffff, measured ff80c0, trigger edges ff00ff, lateness
# points 0096ff. A missing curve fails. The PNG plots erfinv_capture wrote are counted the
# same way (the same drawing code off screen). The panel's own measurements (redraw time,
# rviz's update rate during the capture) are printed from the rviz log.
#
#   test/checks/rviz_monitor.sh BUILD_DIR
# Screenshot: BUILD_DIR/test_results/erfinv_stage/rviz_monitor.png (+ counts in
# rviz_monitor.txt, plots in rviz_monitor_plots/). ERFINV_RVIZ_MONITOR_SENSOR=WxH sets the mock
# camera's sensor (default 320x240; 1936x1216: the full sensor), ERFINV_RVIZ_CONFIG another
# .rviz file (the mutation check: a panel listening to a wrong executed topic must fail),
# ERFINV_RVIZ_LAUNCH_ARGS more launch arguments and ERFINV_RVIZ_CAPTURE_SECONDS the client's
# timeout (image_timeout:=240 and 300 s for the full sensor on a loaded machine).
# rviz may die under Xvfb now and then: the launch respawns it (the topics are latched, so the
# new panel gets the capture again) and the check reports each respawn; a failed capture is
# tried once more (reported as RETRY). Without xvfb-run /
# Xvfb / import / rviz it prints SKIPPED and exits 0; bounded to ~240 s.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck disable=SC1091
source "$here/lib/rviz_check.sh"
rviz_check_init rviz_monitor "${1:?usage: rviz_monitor.sh BUILD_DIR}"
budget=${ERFINV_RVIZ_CHECK_SECONDS:-240}
sensor=${ERFINV_RVIZ_MONITOR_SENSOR:-320x240}
min_px=${ERFINV_RVIZ_MIN_CURVE_PX:-400}
# Each curve colour: min pixels and tolerance. Executed: x(t), v(t), executed - planned and the
# executed PSF (without the executed trajectory only its legend markers stay, ~150 px).
curves=("00ff00:$min_px" "00ffff:$((2 * min_px))" "ff80c0:$((min_px / 2))" "ff00ff:$((min_px / 4)):30"
  "0096ff:$min_px:30")
names=(planned executed measured trigger-edges lateness)
plots_dir="$out/rviz_monitor_plots"
capture_s=${ERFINV_RVIZ_CAPTURE_SECONDS:-90}  # per capture attempt

if [ "${2:-}" = "--inner" ]; then
  # ---- inside xvfb-run: DISPLAY is set ----
  rm -rf "$plots_dir"
  scale=0.25
  [ "$sensor" = 320x240 ] || scale=1.0
  # The abort bound at 0.5 s: on a loaded CI machine the first step can be 100 ms late, which
  # aborts the capture at the lab's 20 ms; this check is about the panel, not the timing.
  # A 20 ms actuation lag: the frames see it, so the measured PSF is fitted, used and drawn
  # (with no fault it only confirms the executed one and is a note, not a curve).
  erfinv_launch_start "$launch_log" mock_capture.launch rviz:=true rviz_respawn:=true \
    sensor_width:="${sensor%x*}" sensor_height:="${sensor#*x}" scene_scale:=$scale \
    abort_lateness_us:=500000 fault_lag:=0.02 ${ERFINV_RVIZ_LAUNCH_ARGS:-} \
    ${ERFINV_RVIZ_CONFIG:+rviz_config:="$ERFINV_RVIZ_CONFIG"}
  echo "$ERFINV_LAUNCH_PID" > "$3"
  erfinv_wait_for_action /coordinator/capture 60 "$launch_log" || { echo "FAIL: no coordinator"; exit 1; }
  # The panel subscribes once rviz is up; the capture's topics are latched, so a late rviz
  # still gets them, but the frame rate is measured during the capture only if it is up before.
  for _ in $(seq 1 60); do
    rostopic info /stage_driver/lateness 2> /dev/null | grep -q "/rviz" && break
    sleep 0.5
  done
  # One capture; a failed one (the loaded machine) is tried once more, and said so.
  for attempt in 1 2; do
    if timeout $((capture_s + 10)) "$build/devel/lib/erfinv_stage/erfinv_capture" --profiles erfinv \
        --x0 0 --xf 120 --x-eps 60 --timeout "$capture_s" --plots "$plots_dir" > "$out/rviz_monitor_client.log" 2>&1; then
      break
    fi
    if [ $attempt -eq 2 ]; then
      echo "FAIL: the capture failed twice:"; cat "$out/rviz_monitor_client.log"; tail -30 "$launch_log"; exit 1
    fi
    echo "RETRY: the capture failed, once more: $(grep -m1 'failed' "$out/rviz_monitor_client.log")"
  done
  grep -E "^erfinv|^plot" "$out/rviz_monitor_client.log"
  rviz_check_region="--inside 181a21"
  if rviz_check_screenshot_until $((SECONDS + 40)) "${curves[@]}"; then ok=1; else ok=0; fi
  echo "$counts" | tee "$out/rviz_monitor.txt"
  echo "screenshot: $shot"
  # The same curves in the PNGs: position (planned, executed, measured, edges), psf (planned).
  png_ok=1
  for f in position speed lateness psf; do
    [ -s "$plots_dir/erfinv_$f.png" ] || { echo "FAIL: no plot $plots_dir/erfinv_$f.png"; png_ok=0; }
  done
  if [ $png_ok -eq 1 ]; then
    c=$(/usr/bin/python3 "$rviz_check_here/count_colours.py" "$plots_dir/erfinv_position.png" \
      00ff00 00ffff ff80c0 --inside 181a21)
    echo "erfinv_position.png: planned executed measured = $c" | tee -a "$out/rviz_monitor.txt"
    read -r p e m <<< "$c"
    [ "$p" -ge "$min_px" ] && [ "$e" -ge "$min_px" ] && [ "$m" -ge "$((min_px / 4))" ] ||
      { echo "FAIL: a curve is missing in erfinv_position.png"; png_ok=0; }
  fi
  respawns=$(grep -c "respawning" "$launch_log" || true)
  [ "${respawns:-0}" -gt 0 ] && echo "NOTE: rviz died and was respawned $respawns time(s)"
  # The panel's measurements (logged once the report came).
  grep -rh "capture monitor: capture" "$ROS_LOG_DIR" 2> /dev/null | tail -1 | sed 's/^/panel: /'
  if [ $ok -ne 1 ] || [ $png_ok -ne 1 ]; then
    i=0
    for spec in "${curves[@]}"; do
      echo "  ${names[$i]}: #${spec%%:*} needs >= $(cut -d: -f2 <<< "$spec") px"; i=$((i + 1))
    done
    echo "FAIL: a curve is missing in the Capture Monitor panel"
    tail -20 "$launch_log"
    exit 1
  fi
  echo "PASS"
  exit 0
fi

rviz_check_outer "${BASH_SOURCE[0]}" "$budget"
