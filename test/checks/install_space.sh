#!/usr/bin/env bash
# The install space works on its own. `cmake --install` into the build's prefix (BUILD_DIR/.install,
# scripts/setup's default), then, in a clean environment that sources only its setup.bash:
#  1. every library, node, tool, benchmark, the plugin XML, launch, config (rviz included), cfg,
#     the public and the generated message headers and the Python message modules are there
#     (the lists come from the source tree), every library our programs need is the prefix's,
#     and the tools start from there;
#  2. nothing installed points into the source, build or devel tree: no absolute path under
#     them but the prefix in any text file, no RPATH/RUNPATH into them in any program;
#  3. a downstream catkin package in a temporary folder finds erfinv_stage, includes
#     erfinv_stage/core/capture_planner.hpp and erfinv_stage/ros/conversions.hpp from the prefix,
#     links erfinv_stage_core (and the ROS layer) and plans Table I: t_f 2.78 s, delta 1.528256;
#  4. roslaunch erfinv_stage mock_capture.launch (its own master on a free port, every nodelet
#     loaded, small mock sensor) and one erfinv capture with the installed erfinv_capture; the
#     nodelet manager must have loaded the plugin library from the prefix.
# Every process it starts is stopped on exit; each phase prints its time.
#
#   test/checks/install_space.sh BUILD_DIR
# Exit 77 (ctest: skipped) when the build's prefix is not BUILD_DIR/.install: the check replaces
# the install there and writes nowhere else. Logs: BUILD_DIR/test_results/erfinv_stage/.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:?usage: install_space.sh BUILD_DIR}" && pwd)
prefix="$build/.install"
out="$build/test_results/erfinv_stage"
mkdir -p "$out"

now() { date +%s.%N; }
since() { /usr/bin/python3 -c 'import sys; print("%.1f" % (float(sys.argv[2]) - float(sys.argv[1])))' "$1" "$(now)"; }
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

if [ "${2:-}" != "--clean-env" ]; then
  configured=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")
  if [ "$configured" != "$prefix" ]; then
    echo "SKIPPED: the build installs into '$configured', not $prefix (scripts/setup's default)."
    echo "This check replaces the install there and writes nowhere else."
    exit 77
  fi
  start=$(now)
  rm -rf "$prefix"
  if ! cmake --install "$build" > "$out/install_space_install.log" 2>&1; then
    echo "FAIL: cmake --install $build:"
    tail -20 "$out/install_space_install.log"
    exit 1
  fi
  echo "installed into $prefix in $(since "$start") s"
  # Nothing of the caller's environment (the devel space's setup) may leak into the rest.
  exec env -i HOME="$build" PATH=/usr/bin:/bin ERFINV_CHECK_START="$start" \
    bash "${BASH_SOURCE[0]}" "$build" --clean-env
fi

# ---- from here on: only the install space's setup.bash ----
tmp=$(mktemp -d)
cleanup() {
  erfinv_launch_stop
  rm -rf "$tmp"
}
trap cleanup EXIT
set +u
# shellcheck disable=SC1091
source "$prefix/setup.bash"
set -u
export ROS_HOSTNAME=localhost ROS_HOME="$tmp/ros_home"
mkdir -p "$ROS_HOME"
# shellcheck disable=SC1091
source "$root/scripts/ros_stack.sh"  # the test harness only: roslaunch comes from the prefix

# ---- 1. what is installed ----
phase=$(now)
[ "$(rospack find erfinv_stage 2> /dev/null)" = "$prefix/share/erfinv_stage" ] ||
  fail "rospack finds erfinv_stage at '$(rospack find erfinv_stage 2>&1)', not in the prefix"
expect_file() { [ -f "$prefix/$1" ] || fail "not installed: $1"; }
expect_program() { [ -x "$prefix/lib/erfinv_stage/$1" ] || fail "not installed: lib/erfinv_stage/$1"; }
expect_file setup.bash
for d in "$root"/src/*/; do
  c=$(basename "$d")
  [ "$c" = nodes ] || expect_file "lib/liberfinv_stage_$c.so"
done
for f in "$root"/src/nodes/*.cpp "$root"/tools/*.cpp "$root"/bench/*.cpp; do
  expect_program "$(basename "$f" .cpp)"
done
for f in "$root"/tools/*.py; do expect_program "$(basename "$f")"; done
expect_file share/erfinv_stage/package.xml
expect_file share/erfinv_stage/nodelet_plugins.xml
# every file of launch/, config/ (config/hal/ included) and cfg/
while IFS= read -r f; do
  expect_file "share/erfinv_stage/${f#"$root"/}"
done < <(find "$root"/launch "$root"/config "$root"/cfg -type f)
for f in "$root"/include/erfinv_stage/*/*.hpp; do expect_file "include/${f#"$root"/include/}"; done
for f in "$root"/msg/*.msg "$root"/srv/*.srv; do
  n=$(basename "$f"); expect_file "include/erfinv_stage/${n%.*}.h"
done
for f in "$root"/action/*.action; do expect_file "include/erfinv_stage/$(basename "$f" .action)Action.h"; done
for f in "$root"/cfg/*.cfg; do expect_file "include/erfinv_stage/$(basename "$f" .cfg)Config.h"; done
py=$(/usr/bin/python3 -c 'import erfinv_stage.msg, erfinv_stage.srv, erfinv_stage.cfg.PlannerConfig
from erfinv_stage.msg import CaptureAction, PSF
print(erfinv_stage.msg.__file__)' 2>&1)
case "$py" in "$prefix"/*) ;; *) fail "the Python messages come from '$py', not the prefix" ;; esac
for f in "$root"/msg/*.msg "$root"/srv/*.srv "$root"/action/*.action; do
  expect_file "share/erfinv_stage/${f#"$root"/}"
done
[ "$(sed -n 's/.*path="\([^"]*\)".*/\1/p' "$prefix/share/erfinv_stage/nodelet_plugins.xml")" = \
  lib/liberfinv_stage_nodelets ] || fail "nodelet_plugins.xml does not name lib/liberfinv_stage_nodelets"
# Every library of ours that an installed program or library needs is in the prefix (no
# RPATH: LD_LIBRARY_PATH from setup.bash finds it there; §2 checks the RPATHs), and the tools
# start (the loader resolves all they need) from the install space.
elves=()
for f in "$prefix"/lib/*.so "$prefix"/lib/erfinv_stage/*; do
  [ "$(head -c 4 "$f" 2> /dev/null | tr -d '\177')" = ELF ] && elves+=("$f")
done
for f in "${elves[@]}"; do
  for lib in $(readelf -d "$f" 2> /dev/null | sed -n 's/.*Shared library: \[\(liberfinv_stage_[a-z]*\.so\)\]/\1/p'); do
    [ -f "$prefix/lib/$lib" ] || fail "$f needs $lib, which is not installed"
  done
done
for t in erfinv_plan erfinv_deblur erfinv_track erfinv_experiment erfinv_capture; do
  "$prefix/lib/erfinv_stage/$t" --help > "$tmp/help.txt" 2>&1 || fail "$t --help: $(head -3 "$tmp/help.txt")"
done
# OpenCV's image codecs are a plugin core loads from its own folder: a PNG round trip through the
# installed erfinv_deblur must load the prefix's.
expect_file lib/liberfinv_stage_opencv_codecs.so
/usr/bin/python3 -c 'import sys, numpy as np; from PIL import Image
Image.fromarray(np.full((8, 9), 128, np.uint8)).save(sys.argv[1])' "$tmp/in.png" &&
  printf '0.25,0.5,0.25\n' > "$tmp/psf.csv" &&
  LD_DEBUG=files LD_DEBUG_OUTPUT="$tmp/ld" "$prefix/lib/erfinv_stage/erfinv_deblur" --input "$tmp/in.png" \
    --psf "$tmp/psf.csv" --iterations 2 --output "$tmp/out.png" > "$tmp/deblur.txt" 2>&1 ||
  fail "erfinv_deblur on a PNG from the prefix: $(tail -3 "$tmp/deblur.txt")"
grep -qh "file=$prefix/lib/liberfinv_stage_opencv_codecs.so " "$tmp"/ld.* ||
  fail "erfinv_deblur did not load the codecs plugin from the prefix: $(grep -h opencv_codecs "$tmp"/ld.* | head -2)"
grep -qF "$prefix/lib/erfinv_stage/erfinv_figures.py" < <("$prefix/lib/erfinv_stage/erfinv_experiment" --help) ||
  fail "erfinv_experiment's default figures script is not the installed one"
echo "1. contents: ${#elves[@]} programs and libraries, their libraries in the prefix ($(since "$phase") s)"

# ---- 2. nothing points into the source, build or devel tree ----
phase=$(now)
stop="[^[:space:]\"'<>;:,(){}]*"  # a path ends at white space, quotes or punctuation
leaks=$(grep -rIoh -e "$root/$stop" -e "$build/$stop" "$prefix" |
  grep -v "^$prefix\(/\|$\)" | sort -u)
[ -z "$leaks" ] || fail "installed text files point into the source/build tree: $(head -5 <<< "$leaks")"
for f in "${elves[@]}"; do
  rp=$(readelf -d "$f" 2> /dev/null | grep -E "R(UN)?PATH" | grep -E "$root|$build")
  [ -z "$rp" ] || fail "$f has an RPATH into the build: $rp"
done
for f in $(find "$prefix"/share/erfinv_stage/launch "$prefix"/share/erfinv_stage/config -type f); do
  grep -nE '(^|[" =])/(work|home|root)/' "$f" && fail "$f holds a machine path"
done
echo "2. no path into $root or $build in the installed files ($(since "$phase") s)"

# ---- 3. a downstream catkin package ----
phase=$(now)
pkg="$tmp/erfinv_downstream"
mkdir -p "$pkg"
cat > "$pkg/package.xml" << 'EOF'
<?xml version="1.0"?>
<package format="2">
  <name>erfinv_downstream</name>
  <version>0.0.0</version>
  <description>A package built on the installed erfinv_stage (install-space check).</description>
  <maintainer email="check@erfinv-stage.invalid">check</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>erfinv_stage</depend>
</package>
EOF
cat > "$pkg/CMakeLists.txt" << 'EOF'
cmake_minimum_required(VERSION 3.16)
project(erfinv_downstream)
set(CMAKE_CXX_STANDARD 17)
find_package(catkin REQUIRED COMPONENTS erfinv_stage)
catkin_package()
list(FILTER erfinv_stage_LIBRARIES INCLUDE REGEX "liberfinv_stage_core[.]so$")
if(NOT erfinv_stage_LIBRARIES)
  message(FATAL_ERROR "erfinv_stage exports no erfinv_stage_core")
endif()
add_executable(plan_table_one main.cpp)
target_include_directories(plan_table_one PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(plan_table_one ${catkin_LIBRARIES})
EOF
cat > "$pkg/main.cpp" << 'EOF'
#include <erfinv_stage/core/capture_planner.hpp>
#include <erfinv_stage/core/psf.hpp>
#include <erfinv_stage/ros/conversions.hpp>

#include <cstdio>

int main() {
  erfinv_stage::CaptureRequest request;  // Table I: x0 0, xf 120, x_eps 60 mm, tau 0.5 s, gamma 3
  request.profile.entry_speed = 50;
  request.paper_timing = true;
  const erfinv_stage::CapturePlan plan = erfinv_stage::plan_capture(request);
  const erfinv_stage::PSF psf = erfinv_stage::to_msg(erfinv_stage::psf_from_profile(*plan.profile, 8));
  std::printf("t_final %.6f delta %.6f psf %u\n", plan.t_final, plan.profile->delta(), psf.width);
}
EOF
if ! { timeout 120 cmake -S "$pkg" -B "$pkg/build" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON &&
       timeout 180 cmake --build "$pkg/build" -- -j2; } > "$out/install_space_downstream.log" 2>&1; then
  fail "the downstream package does not build against the install space:"
  tail -20 "$out/install_space_downstream.log"
else
  got=$("$pkg/build/devel/lib/erfinv_downstream/plan_table_one" 2>&1)
  [ "$got" = "t_final 2.780000 delta 1.528256 psf 49" ] || fail "downstream plan: '$got'"
  grep -oE -e "-I *$root[^ \"]*" -e "-isystem *$root[^ \"]*" "$pkg/build/compile_commands.json" |
    grep -v "$prefix" | grep . && fail "the downstream build includes from the source tree"
  deps=$(ldd "$pkg/build/devel/lib/erfinv_downstream/plan_table_one" 2>&1)
  grep -q "liberfinv_stage_core.so => $prefix/lib/" <<< "$deps" ||
    fail "downstream: erfinv_stage_core not from the prefix: $(grep erfinv <<< "$deps" | tr -s ' \t\n' ' ')"
  echo "3. downstream package: $got ($(since "$phase") s)"
fi

# ---- 4. one capture from the install space ----
phase=$(now)
erfinv_isolated_master install_space
launch_log="$out/install_space_launch.log"
erfinv_launch_start "$launch_log" mock_capture.launch live_deblur:=true \
  sensor_width:=320 sensor_height:=240 scene_scale:=0.25 save_root:="$tmp"
trap cleanup EXIT  # erfinv_launch_start set its own
if erfinv_wait_for_action /coordinator/capture 60 "$launch_log"; then
  echo "   the stack is up after $(since "$phase") s"
  if ! timeout 90 "$prefix/lib/erfinv_stage/erfinv_capture" --profiles erfinv --timeout 60 \
      --out "$tmp/capture" > "$out/install_space_capture.log" 2>&1; then
    fail "the capture from the install space failed:"
    cat "$out/install_space_capture.log"
    tail -20 "$launch_log"
  fi
  grep -q '"success": true' "$tmp/capture/report.json" 2> /dev/null || fail "no successful capture in report.json"
  tail -3 "$out/install_space_capture.log"
  manager=$(pgrep -P "$ERFINV_LAUNCH_PID" -f "__name:=erfinv_manager" | head -1)
  loaded=$(grep -o "/[^ ]*liberfinv_stage_nodelets.so" "/proc/$manager/maps" 2> /dev/null | sort -u)
  [ "$loaded" = "$prefix/lib/liberfinv_stage_nodelets.so" ] ||
    fail "the nodelet manager loaded '$loaded', not the prefix's plugin library"
  services=$(rosservice list 2> /dev/null)
  grep -qx "/deblur/set_parameters" <<< "$services" || fail "the deblur nodelet did not load"
else
  fail "the stack did not come up from the install space"
fi
echo "4. capture from the install space ($(since "$phase") s)"
echo "install-space check: $(since "$ERFINV_CHECK_START") s in all"
if [ $failures -ne 0 ]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "PASS"
