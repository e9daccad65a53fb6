#!/bin/bash
# erfinv_track command line: frames cut from a ViSP scene at known content shifts (integer crops
# are exact; one sub-pixel shift by ImageMagick's bilinear distort), tracked by both methods,
# the JSON checked to 0.05 px; then the error paths (exit status and message).
# Usage: erfinv_track_cli.sh BUILD_DIR
set -euo pipefail
build=${1:?build dir}
tool="$build/devel/lib/erfinv_stage/erfinv_track"
[ -x "$tool" ] || { echo "FAIL: $tool not built"; exit 1; }
scene=/usr/share/visp-images-data/ViSP-images/Klimt/Klimt.png
[ -f "$scene" ] || { echo "FAIL: $scene missing (visp-images-data)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"

# A scene point at (u, v) of ref.png (crop at 120,160) is at (u + dx, v + dy) in a crop at
# (120 - dx, 160 - dy).
crop() { convert "$scene" -colorspace gray -crop "320x240+$1+$2" +repage "$3"; }
crop 120 160 ref.png
crop 113 163 f1.png   # dx  7, dy -3
crop 158 148 f2.png   # dx -38, dy 12
crop  82 160 f3.png   # dx 38, dy 0 (out of order after f2: measured against the reference)
convert "$scene" -colorspace gray -virtual-pixel edge -interpolate bilinear -filter point \
  -distort SRT '0,0 1 0 2.5,-1.25' -crop 320x240+120+160 +repage f4.png   # dx 2.5, dy -1.25
convert -size 320x240 xc:gray50 flat.png

for method in template klt; do
  "$tool" --reference ref.png f1.png f2.png f3.png f4.png --method "$method" --json > "$method.json"
  /usr/bin/python3 - "$method.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
want = {"f1.png": (7, -3), "f2.png": (-38, 12), "f3.png": (38, 0), "f4.png": (2.5, -1.25)}
frames = d["frames"]
assert [f["file"] for f in frames] == list(want), frames
for f in frames:
    assert f["ok"] is True, f
    ex, ey = want[f["file"]]
    err = max(abs(f["dx_px"] - ex), abs(f["dy_px"] - ey))
    assert err <= 0.05, (f, err)
    print("%s %s: dx %.4f dy %.4f (error %.4f px)" % (d["method"], f["file"], f["dx_px"], f["dy_px"], err))
PY
done

# A frame that cannot be tracked is reported, not guessed (exit 3, ok=false, a reason).
set +e
"$tool" --reference ref.png f1.png flat.png --json > lost.json
rc=$?
set -e
[ "$rc" -eq 3 ] || { echo "FAIL: a lost frame gave exit $rc, want 3"; exit 1; }
/usr/bin/python3 -c '
import json, sys
f = json.load(open("lost.json"))["frames"]
assert f[0]["ok"] and not f[1]["ok"] and f[1]["dx_px"] is None and f[1]["reason"], f
print("lost frame:", f[1]["reason"])'

expect_fail() {  # expect_fail WANT_RC WORD -- ARGS...
  local want=$1 word=$2
  shift 3
  set +e
  "$tool" "$@" > out.txt 2> err.txt
  local rc=$?
  set -e
  [ "$rc" -eq "$want" ] || { echo "FAIL: '$*' exit $rc, want $want"; cat err.txt; exit 1; }
  grep -q "$word" err.txt || { echo "FAIL: '$*' stderr lacks '$word':"; cat err.txt; exit 1; }
  echo "ok: $* -> exit $rc: $(head -1 err.txt)"
}
expect_fail 1 textureless -- --reference flat.png f1.png --json
expect_fail 1 missing.png -- --reference missing.png f1.png
expect_fail 2 "template or klt" -- --reference ref.png f1.png --method sift
expect_fail 2 FRAME -- --reference ref.png
echo "PASS"
