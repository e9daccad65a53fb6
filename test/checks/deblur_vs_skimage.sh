#!/bin/bash
# erfinv_deblur --boundary zero --init 0.5 must equal scikit-image's
# richardson_lucy(image, psf, num_iter=N, clip=False) to 1e-4 (issue 6), on small images for
# 1-D (odd, even, transposed), angled and 2-D PSFs. $1 = the build dir.
# Skips (exit 0) only when /usr/bin/python3 has no scikit-image.
set -u
build=${1:?usage: deblur_vs_skimage.sh BUILD_DIR}
here=$(cd "$(dirname "$0")" && pwd)
if ! /usr/bin/python3 -c "import skimage.restoration, scipy.signal, PIL" 2>/dev/null; then
  echo "SKIP: /usr/bin/python3 has no scikit-image (apt-get install python3-skimage)"
  exit 0
fi
tool="$build/devel/lib/erfinv_stage/erfinv_deblur"
if [ ! -x "$tool" ]; then
  echo "FAIL: $tool not built"
  exit 1
fi
exec /usr/bin/python3 "$here/../../bench/compare_skimage" --build "$build" --width 160 --height 96 \
  --iterations 12 --kernels erfinv,erfinv_col,box4x1,angle,gauss7,gauss65 --tolerance 1e-4
