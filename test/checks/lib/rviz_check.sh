# Sourced by the rviz checks (test/checks/rviz_*.sh): run the check's inner part under Xvfb in a
# process group of its own, bounded in time, and clean up every process it started; take
# screenshots until the wanted colours show. The ROS side: scripts/ros_stack.sh.
#
#   source "$here/lib/rviz_check.sh"
#   rviz_check_init NAME BUILD_DIR       # $out, $shot, tool check (SKIPPED + exit 0 without)
#   if [ "${2:-}" = "--inner" ]; then ...; rviz_check_screenshot_until DEADLINE 00ff00:300 ...; fi
#   rviz_check_outer "${BASH_SOURCE[0]}" BUDGET_S

rviz_check_here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
rviz_check_root=$(cd "$rviz_check_here/../.." && pwd)

rviz_check_init() {
  local name=$1
  build=$(cd "${2:?usage: $name.sh BUILD_DIR}" && pwd)
  out="$build/test_results/erfinv_stage"
  mkdir -p "$out"
  shot="$out/$name.png"
  launch_log="$out/${name}_launch.log"
  local tool
  for tool in xvfb-run Xvfb import rviz roslaunch; do
    if ! command -v "$tool" > /dev/null 2>&1 && ! [ -x "/usr/bin/$tool" ]; then
      echo "SKIPPED: rviz check needs '$tool' (Debian: xvfb, imagemagick, rviz; scripts/setup installs them)"
      exit 0
    fi
  done
  export ERFINV_BUILD_DIR="$build"
  # shellcheck disable=SC1091
  source "$rviz_check_root/scripts/env.sh"
  # shellcheck disable=SC1091
  source "$rviz_check_root/scripts/ros_stack.sh"
  # The outer run picks the port and log dir; the inner one (under xvfb-run) inherits them.
  erfinv_isolated_master "$name"
  export ERFINV_ROS_LOG_DIR="$ROS_LOG_DIR"
  export LIBGL_ALWAYS_SOFTWARE=1
}

# Screenshots of the whole (virtual) screen into $shot until every colour RRGGBB:MIN[:TOL] has
# at least MIN pixels, or the wall clock passes DEADLINE ($SECONDS). Sets $counts; returns 0
# when all were seen. $rviz_check_region, if set, limits the counts (count_colours.py's
# "--inside BG" / "--outside BG": inside or outside the Capture Monitor panel).
rviz_check_screenshot_until() {
  local deadline=$1
  shift
  local hex=() mins=() tols=() spec
  for spec in "$@"; do
    IFS=: read -r h m t <<< "$spec"
    hex+=("$h"); mins+=("$m"); tols+=("${t:-40}")
  done
  while :; do
    import -window root "$shot" 2> /dev/null
    if [ -s "$shot" ]; then
      local ok=1 i c
      counts=""
      for i in "${!hex[@]}"; do
        # shellcheck disable=SC2086
        c=$(/usr/bin/python3 "$rviz_check_here/count_colours.py" "$shot" "${hex[$i]}" \
          --tolerance "${tols[$i]}" ${rviz_check_region:-})
        counts+="${hex[$i]}=$c "
        [ "${c:-0}" -ge "${mins[$i]}" ] || ok=0
      done
      [ $ok -eq 1 ] && return 0
    fi
    [ $SECONDS -ge "$deadline" ] && return 1
    sleep 2
  done
}

# Runs SCRIPT BUILD --inner PIDFILE under xvfb-run in its own process group, at most BUDGET s;
# on exit (also timeout, failure, Ctrl-C) stops the roslaunch whose pid the inner part wrote
# into PIDFILE, then the process group (xvfb-run, Xvfb, the inner shell). Exits with the inner
# part's status (124 on timeout).
rviz_check_outer() {
  local script=$1 budget=$2
  rviz_check_work=$(mktemp -d)
  rviz_check_pidfile="$rviz_check_work/roslaunch.pid"
  rviz_check_cleanup() {
    [ -s "$rviz_check_pidfile" ] && erfinv_launch_stop "$(cat "$rviz_check_pidfile")"
    if [ -n "${rviz_check_group:-}" ]; then
      kill -TERM -- "-$rviz_check_group" 2> /dev/null
      sleep 0.5
      kill -KILL -- "-$rviz_check_group" 2> /dev/null
    fi
    rm -rf "$rviz_check_work"
  }
  trap rviz_check_cleanup EXIT
  trap 'exit 130' INT TERM
  local start=$SECONDS rc=124
  # The screen fits config/erfinv_stage.rviz's window (1680 x 1050).
  setsid xvfb-run -a -s "-screen 0 ${ERFINV_RVIZ_SCREEN:-1680x1050x24}" bash "$script" "$build" --inner "$rviz_check_pidfile" &
  rviz_check_group=$!
  while kill -0 "$rviz_check_group" 2> /dev/null; do
    if [ $((SECONDS - start)) -ge "$budget" ]; then
      echo "FAIL: rviz check did not finish within ${budget} s"
      break
    fi
    sleep 0.5
  done
  if ! kill -0 "$rviz_check_group" 2> /dev/null; then
    wait "$rviz_check_group"
    rc=$?
  fi
  echo "rviz check finished in $((SECONDS - start)) s (exit $rc)"
  exit $rc
}
