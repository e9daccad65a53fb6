#!/usr/bin/env bash
# CLI check of erfinv_plan: the issue's done-criteria, the outputs and the error exits.
# Usage: erfinv_plan_cli.sh BUILD_DIR   (exits non-zero on the first failure)
set -uo pipefail
tool="${1:?usage: $0 BUILD_DIR}/devel/lib/erfinv_stage/erfinv_plan"
[ -x "$tool" ] || { echo "FAIL: $tool is not built"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }

# json_get FILE KEY -> the value printed by python (fails when the key is missing)
json_get() { "$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' "$1" "$2"; }
# near A B TOL -> exit 0 when |A - B| <= TOL
near() { "$py" -c 'import sys; a,b,t=map(float,sys.argv[1:]); sys.exit(0 if abs(a-b)<=t else 1)' "$1" "$2" "$3"; }

# 1. Done-criterion: delta 1.528256 and t_f 2.78 with the paper's timing.
if "$tool" --profile erfinv --gamma 3 --entry-speed 50 --paper-timing --json >"$tmp/p.json" 2>"$tmp/p.err"; then
  lines=$(wc -l <"$tmp/p.json")
  [ "$lines" -eq 1 ] && pass "--json prints one line" || fail "--json printed $lines lines"
  for key in profile delta_mm amplitude_s_per_mm t_final_s t_center_s exposure_start_s \
             exposure_end_s min_exposure_speed_mm_s control_effort control_effort_move \
             peak_speed_mm_s peak_accel_mm_s2 entry_accel_mm_s2 executable psf_length; do
    json_get "$tmp/p.json" "$key" >/dev/null 2>&1 || fail "JSON key $key missing"
  done
  d=$(json_get "$tmp/p.json" delta_mm); tf=$(json_get "$tmp/p.json" t_final_s)
  near "$d" 1.528256 5e-7 && pass "delta_mm $d" || fail "delta_mm $d != 1.528256"
  near "$tf" 2.78 1e-9 && pass "t_final_s $tf" || fail "t_final_s $tf != 2.78"
  a=$(json_get "$tmp/p.json" amplitude_s_per_mm)
  near "$a" 0.137340 5e-7 && pass "A $a" || fail "amplitude $a != 0.137340"
  ea=$(json_get "$tmp/p.json" entry_accel_mm_s2)
  near "$ea" -3211.21 0.01 && pass "entry accel $ea" || fail "entry accel $ea != -3211.21"
  e=$(json_get "$tmp/p.json" control_effort)
  near "$e" 310.7861 1e-3 && pass "E $e" || fail "control_effort $e != 310.7861"
  [ "$(json_get "$tmp/p.json" executable)" = "False" ] || fail "a paper-timing plan is executable"
else
  fail "paper-timing plan exited non-zero: $(cat "$tmp/p.err")"
fi

# 2. Done-criterion: --entry-speed 12 fails with one stderr line naming the 12 mm/s bound.
if "$tool" --profile erfinv --gamma 3 --entry-speed 12 --json >"$tmp/o" 2>"$tmp/e"; then
  fail "--entry-speed 12 succeeded"
else
  n=$(wc -l <"$tmp/e")
  { [ "$n" -eq 1 ] && grep -q 'entry' "$tmp/e" && grep -q '12' "$tmp/e" && grep -q 'mm/s' "$tmp/e"; } \
    && pass "--entry-speed 12: $(cat "$tmp/e")" || fail "--entry-speed 12 stderr ($n lines): $(cat "$tmp/e")"
  [ -s "$tmp/o" ] && fail "--entry-speed 12 printed to stdout"
fi

# 3. Bad or infeasible requests: non-zero exit, one stderr line naming the parameter.
expect_error() {  # PARAMETER-WORD ARGS...
  local word=$1; shift
  if "$tool" "$@" >"$tmp/o" 2>"$tmp/e"; then fail "$* succeeded"; return; fi
  local n; n=$(wc -l <"$tmp/e")
  if [ "$n" -eq 1 ] && grep -q -- "$word" "$tmp/e"; then pass "$*: $(cat "$tmp/e")"
  else fail "$* -> ($n lines) $(cat "$tmp/e")"; fi
}
expect_error tau --tau 0
expect_error tau --tau -1
expect_error gamma --gamma 0
expect_error nan --entry-speed nan
expect_error x_eps --x-eps 118
expect_error x_eps --x-eps 1
expect_error xf --travel-max 100
expect_error v_max --v-max 40
expect_error a_max --a-max 1000
expect_error 'largest feasible entry_speed' --a-max 1000
expect_error 'largest feasible entry_speed' --x0 56.99 --a-max 5000
expect_error dt --dt 0 --trajectory "$tmp/t.csv"
expect_error px_per_mm --px-per-mm 0
expect_error profile --profile nosuch
expect_error unrecognised --no-such-flag
expect_error delta --delta 1 --entry-speed 40

# 4. Outputs: the trajectory CSV (both end points, continuous, at rest at both ends), PSF files.
if "$tool" --a-max 5000 --j-max 1e6 --v-max 100 --trajectory "$tmp/t.csv" --dt 1e-3 \
     --psf "$tmp/k.csv" --json >"$tmp/x.json" 2>"$tmp/e"; then
  "$py" - "$tmp/t.csv" "$tmp/x.json" <<'PY' && pass "trajectory CSV" || fail "trajectory CSV"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
plan = json.load(open(sys.argv[2]))
t = [float(r["t"]) for r in rows]; x = [float(r["x"]) for r in rows]; v = [float(r["v"]) for r in rows]
ok = abs(t[0]) < 1e-12 and abs(t[-1] - plan["t_final_s"]) < 1e-9
ok &= abs(x[0]) < 1e-9 and abs(x[-1] - 120) < 1e-9 and abs(v[0]) < 1e-9 and abs(v[-1]) < 1e-9
ok &= all(b >= a - 1e-9 for a, b in zip(x, x[1:])) and max(v) <= 100 + 1e-9
ok &= all(abs(b - a) <= 100 * 1.001e-3 + 1e-9 for a, b in zip(x, x[1:]))  # no position jumps
sys.exit(0 if ok else 1)
PY
  "$py" - "$tmp/k.csv" "$tmp/x.json" <<'PY' && pass "PSF CSV" || fail "PSF CSV"
import json, sys
rows = [l for l in open(sys.argv[1]) if l.strip() and not l.startswith("#")]
k = [float(v) for v in rows[0].split(",")]
plan = json.load(open(sys.argv[2]))
sys.exit(0 if len(rows) == 1 and len(k) == plan["psf_length"] and len(k) % 2 == 1
         and abs(sum(k) - 1) < 1e-5 and min(k) >= 0 else 1)
PY
else
  fail "limited plan exited non-zero: $(cat "$tmp/e")"
fi
if "$tool" --psf "$tmp/k.tiff" >/dev/null 2>"$tmp/e" && [ -s "$tmp/k.tiff" ]; then
  pass "PSF TIFF written"
else
  fail "PSF TIFF: $(cat "$tmp/e")"
fi
"$tool" >"$tmp/s.txt" 2>&1 && grep -q 't_f' "$tmp/s.txt" && pass "readable summary" || fail "summary"

# 5. The demo table: every profile at 25, 50, 100 mm/s.
if "$tool" --table >"$tmp/table.txt" 2>"$tmp/e"; then
  for p in linear parabolic erfinv dwell; do
    c=$(grep -c "^$p " "$tmp/table.txt")
    [ "$c" -eq 3 ] || fail "--table has $c rows for $p"
  done
  grep -qE '^erfinv +50 +1\.528256' "$tmp/table.txt" && pass "--table erfinv row" || fail "--table: $(cat "$tmp/table.txt")"
else
  fail "--table exited non-zero: $(cat "$tmp/e")"
fi

[ "$fails" -eq 0 ] && echo "erfinv_plan_cli: all passed" || echo "erfinv_plan_cli: $fails failure(s)"
[ "$fails" -eq 0 ]
