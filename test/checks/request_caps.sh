#!/usr/bin/env bash
# Bounded resources (core/resource_limits.hpp): a request that would allocate beyond a cap is
# refused BEFORE it allocates, with one line naming the count and the cap. Each tool runs under
# a 1 GB address-space limit (ulimit -v), so an allocation first and a check after would end in
# bad_alloc, not in the message. Finding: `erfinv_plan --px-per-mm 1e9 --psf` grew to 5.6 GB,
# `--steps-per-mm 1e9 --step-times` ended in std::bad_alloc.
# Usage: request_caps.sh BUILD_DIR
set -uo pipefail
bin="${1:?usage: $0 BUILD_DIR}/devel/lib/erfinv_stage"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
# expect TEXT TOOL ARGS...: exit 1 or 2, and stderr holds TEXT (the count, the cap).
expect() {
  local text=$1 tool=$2
  shift 2
  (ulimit -v 1000000; "$bin/$tool" "$@") > "$tmp/out" 2> "$tmp/err"
  local rc=$?
  if { [ "$rc" -eq 1 ] || [ "$rc" -eq 2 ]; } && grep -qF -- "$text" "$tmp/err"; then
    echo "ok: $tool $* -> $rc: $(head -1 "$tmp/err")"
  else
    echo "FAIL: $tool $* -> exit $rc, stderr: $(head -3 "$tmp/err")  (wanted: $text)"
    fails=$((fails + 1))
  fi
}
cap="(the cap on one request"
expect "PSF taps = 6000000001 is invalid: must be <= 4000000 $cap" erfinv_plan --px-per-mm 1e9 --psf "$tmp/k.csv"
expect "step count = 1.2e+11 is invalid: must be <= 10000000 $cap" erfinv_plan --steps-per-mm 1e9 --step-times "$tmp/s.csv"
expect "samples over" erfinv_plan --trajectory "$tmp/t.csv" --dt 1e-12
# An image whose header declares 70000 x 70000 pixels (a 1-row PGM would be read in full;
# OpenCV's decoder checks the header against the cap first).
printf 'P5\n70000 70000\n255\n' > "$tmp/huge.pgm"
head -c 4096 /dev/zero >> "$tmp/huge.pgm"
printf '0.2,0.6,0.2\n' > "$tmp/k3.csv"
expect "images are capped at 64000000 pixels" erfinv_deblur --input "$tmp/huge.pgm" --psf "$tmp/k3.csv" --iterations 2 --output "$tmp/o.png"
# A CSV kernel with more taps than the cap: refused while reading.
/usr/bin/python3 -c 'import sys; sys.stdout.write(",".join(["1"] * 4000001) + "\n")' > "$tmp/big.csv"
printf 'P5\n4 4\n255\n' > "$tmp/small.pgm"; head -c 16 /dev/zero >> "$tmp/small.pgm"
expect "iterations = 1000000 is invalid: must be within [0, 100000]" erfinv_deblur --input "$tmp/small.pgm" --psf "$tmp/k3.csv" --iterations 1000000 --output "$tmp/o.png"
expect "PSFs are capped at that many taps" erfinv_deblur --input "$tmp/small.pgm" --psf "$tmp/big.csv" --iterations 2 --output "$tmp/o.png"
[ "$fails" -eq 0 ] && echo "request_caps: all passed" || echo "request_caps: $fails failure(s)"
[ "$fails" -eq 0 ]
