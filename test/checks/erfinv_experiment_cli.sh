#!/usr/bin/env bash
# erfinv_experiment's command line: bad input is a clear error with exit status 2, and an
# infeasible configuration is a reported row (exit 0), never a crash. $1 = the build dir.
set -u
build=${1:?usage: erfinv_experiment_cli.sh BUILD_DIR}
tool="$build/devel/lib/erfinv_stage/erfinv_experiment"
data="$(cd "$(dirname "${BASH_SOURCE[0]}")/../data/experiment" && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0

# expect STATUS TEXT ARGS...: the tool exits with STATUS and its output contains TEXT.
expect() {
  local status=$1 text=$2
  shift 2
  "$tool" "$@" >"$tmp/out" 2>&1
  local got=$?
  if [[ $got -ne $status ]] || ! grep -qF -- "$text" "$tmp/out"; then
    echo "FAIL: erfinv_experiment $* -> exit $got (want $status), output:"
    sed 's/^/    /' "$tmp/out" | head -20
    echo "    (wanted text: $text)"
    failures=$((failures + 1))
  else
    echo "ok: $* -> $got, '$text'"
  fi
}

[[ -x $tool ]] || { echo "FAIL: $tool not built"; exit 1; }
mkdir "$tmp/empty"
fast=(--iterations 2 --tables II)

expect 0 "Usage: erfinv_experiment" --help
expect 2 "no images given" "${fast[@]}"
expect 2 "image path '$tmp/missing.png' does not exist" "$tmp/missing.png" "${fast[@]}"
expect 2 "holds no image files" "$tmp/empty" "${fast[@]}"
expect 2 "--entry-speeds: 'abc' is not a number" "$data" --entry-speeds 25,abc
expect 2 "--gammas: item 2 of '2,,5' is empty" "$data" --gammas 2,,5
expect 2 "--sigmas: the list is empty" "$data" --sigmas ""
expect 2 "unknown name 'spiral'" "$data" --profiles linear,spiral
expect 2 "unknown name 'sideways'" "$data" --boundary sideways
expect 2 "unknown name 'V'" "$data" --tables II,V
expect 2 "iterations = 0 is invalid" "$data" --iterations 0
expect 2 "smaller than the crop 128x128" "$data" --crop 128x128 "${fast[@]}"
expect 2 "--crop: '12' is not a size WxH" "$data" --crop 12 "${fast[@]}"
expect 2 "unrecognised option" "$data" --no-such-option

# Infeasible: v_e = 5 mm/s is below 2 gamma / tau = 12 mm/s (erfinv) and 4 gamma / tau (dwell).
expect 0 "infeasible [1]" "$data" "${fast[@]}" --entry-speeds 5,50 --csv "$tmp/r.csv" \
  --json "$tmp/r.json" --boundary zero
expect 0 "must be > 2 gamma / tau = 12 mm/s" "$data" "${fast[@]}" --entry-speeds 5,50 \
  --boundary symmetric
if ! grep -q '^II,zero,full,3,5,0.002,erfinv,0,,,.*,infeasible,.*2 gamma / tau' "$tmp/r.csv" ||
   ! grep -q '^II,zero,full,3,50,0.002,erfinv,4,[0-9]' "$tmp/r.csv" ||
   ! grep -q '^II,zero,full,3,5,0.002,linear,4,[0-9]' "$tmp/r.csv"; then
  echo "FAIL: the CSV does not report the infeasible and feasible rows:"
  cat "$tmp/r.csv"
  failures=$((failures + 1))
fi
if ! grep -q '"status": "infeasible"' "$tmp/r.json" || ! grep -q '"t_tests"' "$tmp/r.json"; then
  echo "FAIL: the JSON lacks the infeasible entry or the t-tests"
  failures=$((failures + 1))
fi
# An output that cannot be written: exit 1, naming the file.
expect 1 "cannot write '$tmp/no/dir/r.csv'" "$data" "${fast[@]}" --csv "$tmp/no/dir/r.csv"

if [[ $failures -ne 0 ]]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all erfinv_experiment CLI checks passed"
