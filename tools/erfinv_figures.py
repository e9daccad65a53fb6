#!/usr/bin/python3
"""Figures of the erfinv_experiment tool (run by `erfinv_experiment --figures DIR`).

Reads the tool's results CSV and profile-curves CSV and writes PNGs into --out:
  fig4_rtd.png         residence-time distributions for each v_e (paper Fig. 4)
  fig5_trajectory.png  trajectories x(t) for each v_e, Table I move (Fig. 5)
  fig6_speed.png       exposure-window speed profiles for each v_e (Fig. 6)
  fig7_effort.png      delta against control effort E, E on a log scale (Fig. 7)
  profiles_vN.png      every profile of the run at one v_e (RTD and speed), one per v_e
  table_<T>_mse.png    MSE bar charts with +-1 std error bars, one panel per RL boundary
                       mode and region, for each table of the results
Uses Debian's python3-matplotlib (Agg backend, no display needed).
"""
import argparse
import csv
import math
import os
import sys
from collections import OrderedDict, defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TITLES = {"linear": "Linear", "parabolic": "Parabolic", "erfinv": "Inverse Error",
          "dwell": "Dwell", "uniform": "Uniform RTD", "gaussian": "Gaussian RTD",
          "parabolic_rtd": "Parabolic RTD"}
SWEEP = {"II": ("entry_speed_mm_s", "v_e [mm/s]"), "III": ("gamma_mm", "gamma [mm]"),
         "IV": ("sigma", "sigma")}


def num(text):
    return float(text) if text not in ("", None) else math.nan


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def curves_by(rows, curve, profile=None):
    """{(profile, v_e): (xs, ys, delta)} for one curve kind."""
    out = OrderedDict()
    for r in rows:
        if r["curve"] != curve or (profile and r["profile"] != profile):
            continue
        key = (r["profile"], num(r["entry_speed_mm_s"]))
        xs, ys, _ = out.setdefault(key, ([], [], num(r["delta_mm"])))
        xs.append(num(r["x"]))
        ys.append(num(r["y"]))
    return out


def label_ve(profile, ve, delta):
    text = f"v_e = {ve:g} mm/s"
    if delta and not math.isnan(delta) and delta > 0:
        text += f", delta = {delta:.3f} mm"
    return text


def save(fig, out, name):
    path = os.path.join(out, name)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(path)


def paper_figures(curves, out):
    specs = [("rtd", "fig4_rtd.png", "x - x_eps [mm]", "residence time tau_r [s/mm]",
              "Fig. 4: residence time distribution for varying v_e"),
             ("trajectory", "fig5_trajectory.png", "t [s]", "x [mm]",
              "Fig. 5: trajectories for varying v_e (Table I, constant v_e outside)"),
             ("speed", "fig6_speed.png", "t - t_c [s]", "speed [mm/s]",
              "Fig. 6: exposure speed profiles for varying v_e")]
    for curve, name, xl, yl, title in specs:
        data = curves_by(curves, curve, "erfinv")
        if not data:
            print(f"no erfinv {curve} curves: {name} skipped", file=sys.stderr)
            continue
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for (profile, ve), (xs, ys, delta) in data.items():
            ax.plot(xs, ys, label=label_ve(profile, ve, delta))
        ax.set(xlabel=xl, ylabel=yl, title=title)
        ax.grid(True, alpha=0.3)
        ax.legend()
        save(fig, out, name)
    effort = curves_by(curves, "effort", "erfinv")
    if effort:
        xs, ys, _ = merge(effort)
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        ax.semilogy(xs, ys, "o-", ms=3)
        ax.set(xlabel="delta [mm]", ylabel="control effort E [mm s^-1.5]",
               title="Fig. 7: delta against control effort E")
        ax.grid(True, which="both", alpha=0.3)
        save(fig, out, "fig7_effort.png")


def merge(data):
    xs, ys = [], []
    for (x, y, _) in data.values():
        xs += x
        ys += y
    order = sorted(range(len(xs)), key=lambda i: xs[i])
    return [xs[i] for i in order], [ys[i] for i in order], math.nan


def profile_figures(curves, out):
    speeds = sorted({num(r["entry_speed_mm_s"]) for r in curves if r["curve"] == "rtd"})
    for ve in speeds:
        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
        for curve, ax, xl, yl in (("rtd", a, "x - x_eps [mm]", "tau_r [s/mm]"),
                                  ("speed", b, "t - t_c [s]", "speed [mm/s]")):
            for (profile, v), (xs, ys, _) in curves_by(curves, curve).items():
                if v == ve:
                    ax.plot(xs, ys, label=TITLES.get(profile, profile))
            ax.set(xlabel=xl, ylabel=yl)
            ax.grid(True, alpha=0.3)
            ax.legend()
        a.set_yscale("log")
        fig.suptitle(f"Profiles at v_e = {ve:g} mm/s (Dirac masses of rests not drawn)")
        save(fig, out, f"profiles_v{ve:g}.png")


def table_figures(results, out):
    tables = OrderedDict()
    for r in results:
        tables.setdefault(r["table"], []).append(r)
    for table, rows in tables.items():
        key, xlabel = SWEEP[table]
        panels = OrderedDict()
        for r in rows:
            panels.setdefault((r["boundary"], r["region"]), []).append(r)
        ncols = min(2, len(panels))
        nrows = (len(panels) + ncols - 1) // ncols
        fig, axes = plt.subplots(nrows, ncols, figsize=(6.4 * ncols, 4.2 * nrows),
                                 squeeze=False)
        for ax in axes.flat[len(panels):]:
            ax.set_visible(False)
        for ax, ((boundary, region), prow) in zip(axes.flat, panels.items()):
            values = OrderedDict()
            profiles = []
            for r in prow:
                values.setdefault(num(r[key]), {})[r["profile"]] = r
                if r["profile"] not in profiles:
                    profiles.append(r["profile"])
            width = 0.8 / max(1, len(profiles))
            for k, p in enumerate(profiles):
                xs, ms, ss, bad = [], [], [], []
                for i, v in enumerate(values):
                    r = values[v].get(p)
                    x = i + (k - (len(profiles) - 1) / 2) * width
                    if r is None or r["status"] != "ok":
                        bad.append(x)
                        continue
                    xs.append(x)
                    ms.append(num(r["mse_mean"]))
                    ss.append(0.0 if math.isnan(num(r["mse_std"])) else num(r["mse_std"]))
                ax.bar(xs, ms, width, yerr=ss, capsize=3, label=TITLES.get(p, p))
                for x in bad:
                    ax.text(x, 0, "x", ha="center", va="bottom", color="red")
            ax.set_xticks(range(len(values)))
            ax.set_xticklabels([f"{v:g}" for v in values])
            ax.set(xlabel=xlabel, ylabel="MSE (mean +- std over images)",
                   title=f"RL boundary {boundary}, {region}")
            ax.grid(True, axis="y", alpha=0.3)
            ax.legend(fontsize="small")
        fig.suptitle(f"Table {table}: MSE of reconstructed images (x = infeasible)")
        save(fig, out, f"table_{table}_mse.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", required=True, help="results CSV of erfinv_experiment")
    ap.add_argument("--curves", required=True, help="profile-curves CSV of erfinv_experiment")
    ap.add_argument("--out", required=True, help="directory for the PNGs")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    curves = read_rows(args.curves)
    paper_figures(curves, args.out)
    profile_figures(curves, args.out)
    table_figures(read_rows(args.results), args.out)


if __name__ == "__main__":
    main()
