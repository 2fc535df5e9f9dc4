#!/usr/bin/python3
"""A small sweep driven from Python: noise level against three initialisers, a pandas group-by, a matplotlib figure.

  PYTHONPATH=build/release/python python3 tools/python/sweep_in_python.py [--out results/py_sweep] [--trials 20]

Writes OUT/sweep/ (the sweep's files, docs/sweeps.md) and OUT/trans_err_vs_sigma.png, and prints the table.
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import noisevo  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="results/py_sweep")
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    sweep = os.path.join(a.out, "sweep.yaml")
    with open(sweep, "w") as f:
        f.write("name: py_sweep\nbase: %s\nseed: 1\ntrials: %d\n"
                "axes:\n  - key: noise.sigma_px\n    values: [0.5, 1.0, 2.0]\n"
                "configurations:\n  grid:\n    init: [msac, acransac, magsacpp]\n    refine: [motion]\n" % (
                    os.path.join(HERE, "..", "..", "scenarios", "kitti_like.yaml"), a.trials))
    results, summary = noisevo.sweep(sweep, os.path.join(a.out, "sweep"), threads=a.threads)
    table = results.groupby(["noise.sigma_px", "config"])["trans_err_m"].agg(["mean", "std", "count"]).unstack()
    print((1000 * table["mean"]).round(2).to_string())  # mm
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for config, rows in summary.groupby("config"):
        ax.errorbar(rows["noise.sigma_px"], 1000 * rows["trans_err_m_mean"],
                    yerr=1000 * (rows["trans_err_m_ci95_hi"] - rows["trans_err_m_mean"]), label=config, capsize=3)
    ax.set_xlabel("inlier noise sigma (px)")
    ax.set_ylabel("translation error (mm, 95% CI)")
    ax.legend()
    fig.tight_layout()
    png = os.path.join(a.out, "trans_err_vs_sigma.png")
    fig.savefig(png, dpi=120)
    print("wrote %s and %s" % (os.path.join(a.out, "sweep"), png))


if __name__ == "__main__":
    main()
