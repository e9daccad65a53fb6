#!/usr/bin/env bash
# The README's commands work on this machine as a newcomer types them (finding: rosservice and
# rosrun were missing on a fresh machine). The commands are read from the README's "Running it
# in a lab" and "Tools" sections (```bash blocks, inline `ros...` / `build/...` spans, the
# tools table) and compared with the list below, so that the two cannot drift: a command the
# README shows must be listed here with how it is checked, and every listed one must still be in
# the README. Then, from the install space (cmake --install, a clean environment), on the mock
# stack (its own master, small sensor), every command that needs no hardware is run.
#   run        run as written (in a temporary folder; `build/` is BUILD_DIR)
#   run:ARGS   run with ARGS appended (a shorter benchmark)
#   hardware   needs the STR4 and a camera: not run
#   check:NAME run by test/checks/NAME.sh (which must exist and run that launch file)
#   rostest:NAME run by test/NAME.test (which must exist and include that launch file)
# Usage: readme_commands.sh BUILD_DIR   (exit 77: the build's prefix is not BUILD_DIR/.install)
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:?usage: readme_commands.sh BUILD_DIR}" && pwd)
prefix=$build/.install
readme=$root/README.md

KNOWN=$(cat <<'LIST'
cmake --install build && source build/.install/setup.bash	run
roslaunch erfinv_stage capture.launch camera_id:=<id, IP or serial> trigger_mode:=width rviz:=true	hardware
roslaunch erfinv_stage capture.launch backend:=hal hal_config:=mesa_7i96s image:=...	hardware
roslaunch erfinv_stage hal_stage.launch hal_config:=sim	rostest:hal_stage
rosservice call /stage_driver/assert_position "position: 0.0"	run
rosservice call /stage_driver/reset	run
rosservice call /stage_driver/enable	run
rosrun erfinv_stage erfinv_capture --profiles erfinv --entry-speed 50 --no-refine --out captures	run
build/devel/lib/erfinv_stage/erfinv_bench_timing	run:--seconds 0.5
rosservice call /stage_driver/stop	run
roslaunch erfinv_stage mock_capture.launch rviz:=true	check:rviz_capture
rosrun erfinv_stage erfinv_plan --help	run
rosrun erfinv_stage erfinv_deblur --help	run
rosrun erfinv_stage erfinv_track --help	run
rosrun erfinv_stage erfinv_experiment --help	run
rosrun erfinv_stage erfinv_capture --help	run
rosrun erfinv_stage erfinv_bench_timing --help	run
rosrun erfinv_stage erfinv_bench_rl --help	run
rosrun erfinv_stage erfinv_bench_track --help	run
rosrun erfinv_stage erfinv_bench_hal --help	run
rosrun erfinv_stage erfinv_bench_design --help	run
rosrun erfinv_stage erfinv_bench_render --help	run
bench/erfinv_bench_capture --help	run
bench/compare_skimage --help	run
bench/rl_scaling --help	run
LIST
)

fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }

# ---- the README's commands ----
readme_commands() {
  /usr/bin/python3 - "$readme" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
wanted = ("Running it in a lab", "Tools")
sections = re.split(r"^## ", text, flags=re.M)
starts = ("roslaunch ", "rosrun ", "rosservice ", "rostopic ", "rosnode ", "cmake --install",
          "build/devel/lib/", "source ")
out = []
for s in sections:
    title = s.split("\n", 1)[0].strip()
    if title not in wanted:
        continue
    for block in re.findall(r"```bash\n(.*?)```", s, flags=re.S):
        out += [l.split(" #")[0].strip() for l in block.splitlines() if l.strip() and not l.strip().startswith("#")]
    body = re.sub(r"```.*?```", "", s, flags=re.S)
    out += [c.strip() for c in re.findall(r"`([^`\n]+)`", body) if c.startswith(starts)]
    # the tools table: one "--help" per tool in its first column (the lab section's tables
    # list settings, not tools)
    for row in re.findall(r"^\| (`[^|]+`) \|", body if title == "Tools" else "", flags=re.M):
        for tool in re.findall(r"`([^`]+)`", row):
            out.append(tool + " --help" if tool.startswith("bench/") else "rosrun erfinv_stage %s --help" % tool)
seen = set()
for c in out:
    if c not in seen and not c.startswith("tool "):
        seen.add(c)
        print(c)
PY
}
mapfile -t in_readme < <(readme_commands)
declare -A how=()
while IFS=$'\t' read -r cmd h; do how[$cmd]=$h; done <<< "$KNOWN"
for c in "${in_readme[@]}"; do
  [ -n "${how[$c]:-}" ] || fail "the README shows '$c', which this check does not know: add it to KNOWN with how it is checked"
done
for c in "${!how[@]}"; do
  printf '%s\n' "${in_readme[@]}" | grep -qxF -- "$c" || fail "KNOWN lists '$c', which the README no longer shows"
done
echo "the README's lab and tools sections show ${#in_readme[@]} commands"

configured=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")
if [ "$configured" != "$prefix" ]; then
  echo "SKIPPED: the build installs into '$configured', not $prefix"
  exit 77
fi

# ---- run them: the install space, a clean environment, the mock stack ----
tmp=$(mktemp -d)
cleanup() {
  erfinv_launch_stop 2> /dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
cd "$tmp" || exit 1
ln -s "$build" build  # `build/...` as the README writes it, from "the repository"
ln -s "$root/bench" bench
run_clean() {  # a command in a clean environment that sources only the install space
  env -i HOME="$tmp" PATH=/usr/bin:/bin ROS_HOSTNAME=localhost ROS_MASTER_URI="${ROS_MASTER_URI:-}" \
    ROS_HOME="$tmp/ros_home" bash -c "set -e; cd '$tmp'; source build/.install/setup.bash; $1"
}
export ROS_HOME=$tmp/ros_home
mkdir -p "$ROS_HOME"
if ! run_clean "cmake --install build > install.log 2>&1"; then
  fail "cmake --install build"
  tail -20 "$tmp/install.log"
  exit 1
fi
pass "cmake --install build && source build/.install/setup.bash"
set +u
# shellcheck disable=SC1091
source "$prefix/setup.bash"
set -u
export ROS_HOSTNAME=localhost
# shellcheck disable=SC1091
source "$root/scripts/ros_stack.sh"
erfinv_isolated_master readme
erfinv_launch_start "$tmp/mock.log" mock_capture.launch sensor_width:=160 sensor_height:=120 \
  scene_scale:=0.2
erfinv_wait_for_action /coordinator/capture 90 "$tmp/mock.log" || { fail "the mock stack did not come up"; exit 1; }

for c in "${in_readme[@]}"; do
  h=${how[$c]:-}
  case $h in
    run | run:*)
      [[ $c == cmake\ --install* ]] && continue
      extra=""
      [[ $h == run:* ]] && extra=" ${h#run:}"
      if out=$(run_clean "$c$extra" 2>&1); then
        if [[ $c == rosservice\ call* ]] && ! grep -q "success: True" <<< "$out"; then
          fail "$c: $(tr '\n' ' ' <<< "$out" | cut -c1-300)"
        else
          pass "$c$extra"
        fi
      else
        fail "$c$extra: $(tail -5 <<< "$out" | tr '\n' ' ' | cut -c1-400)"
      fi
      ;;
    hardware) echo "not run (needs the STR4 and a camera): $c" ;;
    rostest:*)
      f=$root/test/${h#rostest:}.test
      launch=$(grep -o '[a-z_]*\.launch' <<< "$c")
      [ -f "$f" ] && grep -q "$launch" "$f" && pass "$c: run by test/${h#rostest:}.test" ||
        fail "$c: test/${h#rostest:}.test does not include $launch"
      ;;
    check:*)
      f=$here/${h#check:}.sh
      launch=$(grep -o '[a-z_]*\.launch' <<< "$c")
      [ -f "$f" ] && grep -q "$launch" "$f" && pass "$c: run by test/checks/${h#check:}.sh" ||
        fail "$c: test/checks/${h#check:}.sh does not run $launch"
      ;;
  esac
done
[ -f "$tmp/captures/report.json" ] && pass "erfinv_capture wrote captures/report.json" ||
  fail "erfinv_capture wrote no captures/report.json"
[ "$fails" -eq 0 ] && echo "readme_commands: all checks passed" || echo "readme_commands: $fails failure(s)"
exit $((fails > 0))
