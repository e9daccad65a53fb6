# Sourced by the scripts: the ROS environment of the build's devel space, with logs kept
# inside the build tree and a host name that always resolves.
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${ERFINV_BUILD_DIR:-$root/build}
export PATH=/usr/bin:$PATH
# setup.bash reads unset variables: source it without nounset, then restore the caller's mode.
case $- in *u*) _erfinv_nounset=1 ;; *) _erfinv_nounset= ;; esac
set +u
# shellcheck disable=SC1091
source "$build/devel/setup.bash"
if [ -n "$_erfinv_nounset" ]; then set -u; fi
unset _erfinv_nounset
export ROS_HOSTNAME=${ROS_HOSTNAME:-localhost}
export ROS_MASTER_URI=${ROS_MASTER_URI:-http://localhost:11311}
export ROS_HOME=${ROS_HOME:-$build/ros_home}
export ROS_LOG_DIR=${ROS_LOG_DIR:-$ROS_HOME/log}
mkdir -p "$ROS_HOME"
