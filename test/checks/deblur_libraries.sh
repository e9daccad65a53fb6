#!/bin/bash
# erfinv_deblur links only what it uses (issue 17: start-up was most of a whole-process run):
# no OpenCV imgcodecs, ViSP, ROS, Qt, Aravis or LinuxCNC among the libraries it loads; a run on
# TIFF (in, PSF, out) never loads imgcodecs; a PNG loads it on demand through core's codecs
# plugin and restores as before. $1 = the build dir. Prints the library counts.
set -u
build=${1:?usage: deblur_libraries.sh BUILD_DIR}
tool="$build/devel/lib/erfinv_stage/erfinv_deblur"
[ -x "$tool" ] || { echo "FAIL: $tool not built"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

libs=$(ldd "$tool") || fail "ldd $tool"
unwanted=$(grep -oE "lib(opencv_imgcodecs|visp|roscpp|Qt5|aravis|linuxcnchal|gdal)[^ ]*" <<< "$libs" | sort -u)
[ -z "$unwanted" ] || fail "erfinv_deblur links $(tr '\n' ' ' <<< "$unwanted")"

/usr/bin/python3 - "$tmp" <<'PY' || fail "cannot write the test images (python3-pil, python3-numpy)"
import sys, numpy as np
from PIL import Image
d = sys.argv[1]
rng = np.random.default_rng(3)
img = rng.uniform(0.2, 0.8, (24, 32)).astype(np.float32)
Image.fromarray(img, mode="F").save(d + "/in.tif")
Image.fromarray((img * 255).astype(np.uint8)).save(d + "/in.png")
np.savetxt(d + "/psf.csv", [[0.25, 0.5, 0.25]], delimiter=",")
Image.fromarray(np.array([[0.25, 0.5, 0.25]], dtype=np.float32), mode="F").save(d + "/psf.tif")
PY

# LD_DEBUG=files names every object the loader opens (at start-up and by dlopen).
run() {  # run <log> <tool args...>
  local log=$1; shift
  LD_DEBUG=files LD_DEBUG_OUTPUT="$tmp/$log" "$tool" "$@" > "$tmp/$log.out" 2>&1 ||
    fail "erfinv_deblur $*: $(tail -3 "$tmp/$log.out")"
  cat "$tmp/$log".* > "$tmp/$log.all"
}
count() { grep -c "file=.*\[0\];  generating link map" "$tmp/$1.all"; }
run tiff --input "$tmp/in.tif" --psf "$tmp/psf.tif" --iterations 3 --output "$tmp/out.tif"
! grep -q "file=[^ ]*libopencv_imgcodecs" "$tmp/tiff.all" || fail "a TIFF-only run loaded OpenCV's imgcodecs"
! grep -q "file=[^ ]*opencv_codecs" "$tmp/tiff.all" || fail "a TIFF-only run loaded the codecs plugin"
run png --input "$tmp/in.png" --psf "$tmp/psf.csv" --iterations 3 --output "$tmp/out.png"
grep -q "file=[^ ]*liberfinv_stage_opencv_codecs.so" "$tmp/png.all" || fail "a PNG run did not load the codecs plugin"
[ -s "$tmp/out.png" ] || fail "no PNG written"
echo "PASS: erfinv_deblur loads $(count tiff) libraries on TIFF, $(count png) on PNG (imgcodecs on demand)"
