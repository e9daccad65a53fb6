#!/usr/bin/env bash
# The recommendation, reduced for CI (scripts/recommendation_study is the full study): on the
# four 64 x 64 test images, the predictor must still order the measured RL errors (and match
# their level in the symmetric mode within a factor 1.6), the pick must
# be within 5 % of the best feasible candidate, optimal must beat erfinv and linear where dwell is
# infeasible, and erfinv_plan --recommend must print (and --json give) one row per candidate
# with the binding limits. Deterministic (seeded noise). $1 = the build dir.
set -uo pipefail
build=${1:?usage: recommendation.sh BUILD_DIR}
bin="$build/devel/lib/erfinv_stage"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
data="$here/../data/experiment"
report="$here/../../tools/erfinv_recommendation_report.py"
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "ok: $*"; }

# ---- erfinv_plan --recommend ----
plan="$bin/erfinv_plan"
if "$plan" --recommend --a-max 300 --entry-speeds 20,50 --json >"$tmp/r.json" 2>"$tmp/e"; then
  "$py" - "$tmp/r.json" <<'PY' && ok=1 || ok=0
import json, sys
r = json.load(open(sys.argv[1]))
rows = r["candidates"]
names = [(c["profile"], c["entry_speed_mm_s"]) for c in rows]
assert len(rows) == 2 + 4 * 2, names
assert sum(c["pick"] for c in rows) == 1 and rows[r["pick"]]["pick"]
feasible = [c for c in rows if c["feasible"]]
best = min(feasible, key=lambda c: c["predicted_mse"])
assert rows[r["pick"]]["predicted_mse"] <= best["predicted_mse"] * 1.001, (r["pick"], best)
assert rows[r["pick"]]["profile"] == "optimal" and rows[r["pick"]]["entry_speed_mm_s"] == 20, r["reason"]
for c in rows:
    if c["feasible"]:
        assert c["peak_accel_mm_s2"] <= 300 * (1 + 1e-9), c
        for k in ("t_final_s", "control_effort", "predicted_mse"):
            assert c[k] is not None, (k, c)
    else:
        assert c["binding"] in ("a_max", "profile") and c["reason"], c
ruled = {c["profile"] for c in rows if not c["feasible"] and c["entry_speed_mm_s"] == 50}
assert ruled == {"parabolic_rtd", "erfinv", "dwell", "optimal"}, ruled
assert r["reason"].startswith("optimal at 20 mm/s"), r["reason"]
PY
  [ "$ok" = 1 ] && pass "--recommend --a-max 300 --json" || fail "--recommend --json rows"
else
  fail "--recommend --a-max 300 exited non-zero: $(cat "$tmp/e")"
fi
"$plan" --recommend --entry-speeds 50 >"$tmp/r.txt" 2>&1
grep -q "^dwell .*<- pick" "$tmp/r.txt" && grep -q "^pick: dwell at 50 mm/s" "$tmp/r.txt" &&
  pass "unconstrained at 50 mm/s: dwell (optimal ties it)" || { fail "unconstrained pick"; cat "$tmp/r.txt"; }
if "$plan" --recommend --v-min 30 --entry-speeds 50 >"$tmp/r.txt" 2>&1; then
  fail "--v-min 30 (nothing fits) exited 0"
else
  grep -q "no pick: no candidate fits" "$tmp/r.txt" && grep -q "v_min \[" "$tmp/r.txt" &&
    pass "--v-min 30: no pick, rows name v_min" || { fail "--v-min 30 output"; cat "$tmp/r.txt"; }
fi
if "$plan" --profile optimal --entry-speed 20 --a-max 300 --trajectory "$tmp/t.csv" --dt 1e-4 \
     >"$tmp/o.txt" 2>&1; then
  "$py" - "$tmp/t.csv" <<'PY' && ok=1 || ok=0
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert max(abs(float(r["a"])) for r in rows) <= 300 * (1 + 1e-9)
assert min(float(r["v"]) for r in rows) >= -1e-9
PY
  [ "$ok" = 1 ] && grep -q "design      optimal at 20 mm/s" "$tmp/o.txt" &&
    pass "--profile optimal: designed, planned, |a| <= a_max" || fail "--profile optimal trajectory"
else
  fail "--profile optimal: $(cat "$tmp/o.txt")"
fi
for bad in "--sigma -1" "--boundary sideways" "--predictor magic" "--scene $tmp/missing.png" \
           "--entry-speeds 20,x" "--frame 12"; do
  # shellcheck disable=SC2086
  if "$plan" --recommend $bad >"$tmp/o" 2>"$tmp/e"; then fail "--recommend $bad succeeded"
  elif [ "$(wc -l <"$tmp/e")" -eq 1 ]; then pass "--recommend $bad: $(cat "$tmp/e")"
  else fail "--recommend $bad: $(cat "$tmp/e")"; fi
done

# ---- erfinv_experiment under limits, with optimal and recommend ----
exp="$bin/erfinv_experiment"
args=("$data" --tables II,IV --entry-speeds 15,20,50 --sigmas 0,0.01,0.02 --threads 2
      --profiles linear,parabolic,parabolic_rtd,erfinv,dwell,optimal,recommend)
for set in none a300; do
  extra=()
  [ "$set" = a300 ] && extra=(--a-max 300)
  if "$exp" "${args[@]}" "${extra[@]}" --csv "$tmp/$set.csv" --json "$tmp/$set.json" \
       >"$tmp/$set.txt" 2>"$tmp/$set.err"; then
    pass "erfinv_experiment ($set): $(tail -1 "$tmp/$set.err")"
  else
    fail "erfinv_experiment ($set) exited non-zero: $(cat "$tmp/$set.err")"
    continue
  fi
  # The predictor orders the measured errors (full frame), for each boundary.
  "$py" - "$tmp/$set.json" <<'PY' && ok=1 || ok=0
import json, sys
j = json.load(open(sys.argv[1]))
rho = {(a["boundary"], a["region"]): a["spearman"] for a in j["predictor"]["agreement"]}
print("   rho", {k: round(v, 4) for k, v in rho.items()})
assert rho[("zero", "full")] >= 0.9 and rho[("symmetric", "full")] >= 0.9, rho
# And its level: symmetric full-frame predictions within a factor 1.6 of the measured MSE
# above 1e-4 (below it RL's own floor, float arithmetic and clipping, weighs in).
for row in j["results"]:
    if row["boundary"] != "symmetric" or row["region"] != "full":
        continue
    for p in row["profiles"]:
        if p["status"] == "ok" and p["mse_mean"] > 1e-4:
            ratio = p["predicted_mse"] / p["mse_mean"]
            assert 1 / 1.6 <= ratio <= 1.6, (row["table"], row["entry_speed_mm_s"], row["sigma"], p["profile"], ratio)
PY
  [ "$ok" = 1 ] && pass "$set: Spearman >= 0.9 (full frame, both boundaries), levels within 1.6x" ||
    { fail "$set: predictor ranking"; grep -A4 "^PREDICTED" "$tmp/$set.txt"; }
done
# Under a_max 300 the window-bound profiles at 50 mm/s are infeasible rows naming a_max; the
# recommend rows name their pick; both in the CSV with the existing columns.
grep -q '^II,zero,full,3,50,0.002,erfinv,0,.*,infeasible,.*a_max = 300' "$tmp/a300.csv" &&
  grep -q '^II,symmetric,full,3,50,0.002,optimal,0,.*,infeasible,.*largest feasible entry_speed' "$tmp/a300.csv" &&
  grep -q '^II,symmetric,full,3,20,0.002,recommend,4,[0-9].*,ok,"\?picked optimal at 20 mm/s' "$tmp/a300.csv" &&
  pass "a300 CSV: infeasible rows name a_max; recommend names its pick" ||
  { fail "a300 CSV rows"; grep -E ',(erfinv|optimal|recommend),' "$tmp/a300.csv" | head; }
# The pick within 5 % of the best feasible candidate; under a_max 300, optimal beats erfinv and
# linear where dwell is infeasible (v_e 15 and 20 mm/s: below 4 gamma / tau), paired t-test
# p < 0.05. (Unconstrained, four 64 px images are too few for that test to be decided every
# time: there it is printed, not required; scripts/recommendation_study requires it.)
if "$py" "$report" --picks-only none "none=$tmp/none.json" "a_max 300=$tmp/a300.json" \
     >"$tmp/report.txt"; then
  pass "report: $(grep -c 'beats' "$tmp/report.txt") paired t-tests won, picks within 5 %"
else
  fail "report"; cat "$tmp/report.txt"
fi
grep "within" "$tmp/report.txt"

if [ "$fails" -ne 0 ]; then
  echo "$fails recommendation check(s) failed"
  exit 1
fi
echo "all recommendation checks passed"
