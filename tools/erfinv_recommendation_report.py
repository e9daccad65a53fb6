#!/usr/bin/python3
"""Summarises erfinv_experiment runs for the recommendation study (docs/recommendation.md).

  erfinv_recommendation_report.py [--markdown] [--tolerance 0.05] [--picks-only NAME]
                                  [--validation NAME=RESULTS.json ...] NAME=RESULTS.json ...

For every --validation run (erfinv_experiment's default configurations, no limits): the
predictor's Spearman rank correlation with the measured mean MSE per RL boundary and region,
failing below --min-spearman (default 0.9) on the full frame for the rl predictor (others,
e.g. wiener, are printed for comparison).
For every run (a limit set) and RL boundary, over the full-frame rows:
  - the predictor's Spearman rank correlation with the measured mean MSE (the run's own figure);
  - per configuration: the best feasible candidate's measured mean MSE, the recommended
    profile's, and whether the pick is within the tolerance (default 5 %);
  - where dwell is infeasible: the paired t-tests of optimal against erfinv and linear;
  - the limit-set table: predicted and measured mean MSE of every candidate.
Exit status 1 when a validation rho is below the bound, a pick misses the tolerance or optimal fails to beat erfinv or linear
(mean difference < 0 and p < 0.05) where dwell is infeasible (not counted for the runs named
by --picks-only); 0 otherwise.
"""
import argparse
import json
import sys

CANDIDATES = ["linear", "parabolic", "parabolic_rtd", "erfinv", "dwell", "optimal"]


def fmt(v):
    return "-" if v is None else f"{v:.3e}"


def config_label(row):
    t = row["table"]
    if t == "II":
        return f"II v_e {row['entry_speed_mm_s']:g}"
    if t == "III":
        return f"III gamma {row['gamma_mm']:g}"
    return f"IV sigma {row['sigma']:g}"


def load(spec):
    name, _, path = spec.partition("=")
    if not path:
        sys.exit(f"erfinv_recommendation_report: '{spec}' is not NAME=FILE")
    with open(path) as f:
        return name, json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="NAME=RESULTS.json (erfinv_experiment --json)")
    ap.add_argument("--tolerance", type=float, default=0.05)
    ap.add_argument("--markdown", action="store_true", help="print the limit-set tables as markdown")
    ap.add_argument("--picks-only", action="append", default=[],
                    help="a run whose t-tests are printed but do not fail the report")
    ap.add_argument("--validation", action="append", default=[], metavar="NAME=RESULTS.json",
                    help="a run whose Spearman rank correlations are tabulated and checked")
    ap.add_argument("--min-spearman", type=float, default=0.9)
    a = ap.parse_args()
    failures = []
    if a.validation:
        print("== predictor validation: Spearman rank correlation of the predicted error with the "
              "measured mean RL MSE over every feasible configuration")
        if a.markdown:
            print()
            print("| run | images | predictor | RL boundary | region | configurations | Spearman rho |")
            print("|---|---|---|---|---|---|---|")
        for name, res in (load(spec) for spec in a.validation):
            model = res["predictor"]["model"]
            for ag in res["predictor"]["agreement"]:
                rho = ag["spearman"]
                if a.markdown:
                    print(f"| {name} | {len(res['images'])} | {model} | {ag['boundary']} | {ag['region']} | "
                          f"{ag['n']} | {'-' if rho is None else f'{rho:.4f}'} |")
                else:
                    print(f"   {name:24s} {model:6s} {ag['boundary']:9s} {ag['region']:8s} n {ag['n']:3d}  "
                          f"rho {'n/a' if rho is None else f'{rho:.4f}'}")
                # The bound is the project's predictor's (rl); others are shown for comparison.
                if model == "rl" and ag["region"] == "full" and (rho is None or rho < a.min_spearman):
                    failures.append(f"{name} {ag['boundary']}: Spearman {rho} < {a.min_spearman}")
        if a.markdown:
            print()
    for name, res in (load(spec) for spec in a.runs):
        cfg = res["config"]
        print(f"== {name}: a_max {cfg['a_max_mm_s2']:g}, v_max {cfg['v_max_mm_s']:g}, "
              f"v_min {cfg['v_min_mm_s']:g} (0 = none); {len(res['images'])} images; "
              f"scene exponent {res['spectrum']['exponent']:.3f}")
        for ag in res["predictor"]["agreement"]:
            rho = ag["spearman"]
            print(f"   Spearman predicted vs measured: {ag['boundary']:9s} {ag['region']:8s} "
                  f"n {ag['n']:3d}  rho {rho:.4f}" if rho is not None else "   rho n/a")
        for boundary in cfg["boundaries"]:
            rows = [r for r in res["results"] if r["boundary"] == boundary and r["region"] == "full"]
            within = total = 0
            table = []
            for r in rows:
                prof = {p["profile"]: p for p in r["profiles"]}
                feas = [p for n, p in prof.items() if n != "recommend" and p["status"] == "ok"]
                rec = prof.get("recommend")
                if not feas or rec is None:
                    continue
                best = min(feas, key=lambda p: p["mse_mean"])
                total += 1
                if rec["status"] == "ok":
                    excess = rec["mse_mean"] / best["mse_mean"] - 1
                    ok = excess <= a.tolerance
                    within += ok
                    pick = rec["reason"].split(":")[0].replace("picked ", "")
                else:
                    excess, ok, pick = float("inf"), False, "none"
                if not ok:
                    failures.append(f"{name} {boundary} {config_label(r)}: recommend {pick} "
                                    f"{fmt(rec.get('mse_mean'))} vs best {best['profile']} "
                                    f"{fmt(best['mse_mean'])}")
                table.append((r, prof, best, pick, excess))
                # Where dwell is infeasible: optimal against erfinv and linear, paired.
                d = prof.get("dwell")
                if d is not None and d["status"] != "ok" and prof.get("optimal", {}).get("status") == "ok":
                    for other in ("erfinv", "linear"):
                        t = next((t for t in r["t_tests"] if {t["a"], t["b"]} == {"optimal", other}), None)
                        if t is None:
                            print(f"   {boundary:9s} {config_label(r)}: dwell infeasible; {other} "
                                  f"infeasible too (no test)")
                            continue
                        diff = t["mean_difference"] if t["a"] == "optimal" else -t["mean_difference"]
                        p = t["p_two_sided"]
                        # The same window (optimal's optimum is the fixed profile itself): every
                        # image restores identically, t is undefined.
                        same = diff == 0 and not t["std_difference"]
                        beats = diff < 0 and p is not None and p < 0.05
                        tt = t["t"] if t["t"] is None or t["a"] == "optimal" else -t["t"]
                        verdict = ("TIES (the same window)" if same else
                                   "beats" if beats else "DOES NOT BEAT")
                        print(f"   {boundary:9s} {config_label(r)}: dwell infeasible; optimal - {other} "
                              f"= {diff:.3e} (n {t['n']}, t {'-' if tt is None else f'{tt:.3g}'}, "
                              f"p {'-' if p is None else f'{p:.3g}'}) {verdict}")
                        if not beats and name not in a.picks_only:
                            failures.append(f"{name} {boundary} {config_label(r)}: optimal does not beat "
                                            f"{other}" + (" (the same window)" if same else ""))
            print(f"   {boundary:9s}: recommend within {100 * a.tolerance:g} % of the best feasible "
                  f"candidate in {within} of {total} configurations")
            if a.markdown:
                print()
                print(f"| {name}, RL {boundary} | " + " | ".join(CANDIDATES) + " | pick (excess) |")
                print("|---|" + "---|" * (len(CANDIDATES) + 1))
                for r, prof, best, pick, excess in table:
                    cells = []
                    for c in CANDIDATES:
                        p = prof.get(c)
                        if p is None:
                            cells.append("")
                        elif p["status"] != "ok":
                            cells.append("infeasible")
                        else:
                            cells.append(f"{fmt(p['predicted_mse'])} / {fmt(p['mse_mean'])}")
                    print(f"| {config_label(r)} | " + " | ".join(cells) +
                          f" | {pick} ({100 * excess:+.1f} %) |")
                print()
    if failures:
        print("FAILED:")
        for f in failures:
            print("  " + f)
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
