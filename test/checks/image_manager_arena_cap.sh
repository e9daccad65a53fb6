#!/usr/bin/env bash
# The image nodelet manager of each shipped stack launch runs with glibc's malloc arenas capped
# (MALLOC_ARENA_MAX = the launch's image_arena_max, default 1; 0: no cap), and the stage
# driver's manager without a cap. Why (core/heap_retention.hpp): with the heap retention thresholds, every
# per-thread arena keeps its own peak of free memory resident, and the image manager's RSS
# ratchets up capture after capture (bench/erfinv_soak). The cap only works from the process's
# start, so the launch sets it in the manager's environment; this check reads the launch files
# as roslaunch does (no master) and fails when the environment is missing or wrong.
# Usage: image_manager_arena_cap.sh BUILD_DIR
set -uo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
export ERFINV_BUILD_DIR=$(cd "${1:?usage: image_manager_arena_cap.sh BUILD_DIR}" && pwd)
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
/usr/bin/python3 - "$root" <<'PY'
import sys
import roslaunch.config
import roslaunch.xmlloader

root = sys.argv[1]
def managers(launch, argv=()):
    config = roslaunch.config.ROSLaunchConfig()
    roslaunch.xmlloader.XmlLoader().load(f"{root}/launch/{launch}", config, argv=list(argv), verbose=False)
    return {n.name: dict(n.env_args) for n in config.nodes if n.args == "manager"}

problems = []
def expect(launch, argv, image_cap):
    m = managers(launch, argv)
    label = f"{launch} {' '.join(argv)}".strip()
    print(f"{label}: " + ", ".join(f"{k} {v or '{}'}" for k, v in sorted(m.items())))
    image = m.get("erfinv_manager")
    stage = m.get("stage_manager")
    if image is None or stage is None:
        problems.append(f"{label}: no erfinv_manager / stage_manager node ({sorted(m)})")
        return
    got = image.get("MALLOC_ARENA_MAX")
    if got != image_cap:
        problems.append(f"{label}: the image manager's MALLOC_ARENA_MAX is {got!r}, expected {image_cap!r}")
    if "MALLOC_ARENA_MAX" in stage:
        problems.append(f"{label}: the stage manager has MALLOC_ARENA_MAX = {stage['MALLOC_ARENA_MAX']!r}: "
                        "its locked, pre-faulted process keeps glibc's arenas")

for launch in ("mock_capture.launch", "capture.launch"):
    expect(launch, [], "1")
    expect(launch, ["image_arena_max:=4"], "4")   # the argument reaches the environment
    expect(launch, ["image_arena_max:=0"], None)  # 0: glibc's default, no variable
for p in problems:
    print("FAIL:", p)
sys.exit(1 if problems else 0)
PY
