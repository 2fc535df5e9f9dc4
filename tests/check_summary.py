#!/usr/bin/python3
"""Recomputes a sweep's summary.csv from its results.csv, independently of noisevo, and compares.

usage: check_summary.py SWEEP_DIR

Every statistic is recomputed here with numpy and scipy (the Student-t quantile of the 95% CI comes from
scipy.stats.t.ppf, not from noisevo's Boost.Math call), grouped by (cell, config) as docs/sweeps.md defines
them. Exits 0 when every value agrees to 1e-6 relative (summary.csv prints 9 significant digits), 1 with the
first disagreements otherwise.
"""
import csv
import math
import sys

import numpy as np
from scipy import stats

METRICS = ["rot_err_deg", "trans_err_m", "trans_err_percent"]
ERRORS = ["e_wx", "e_wy", "e_wz", "e_tx", "e_ty", "e_tz"]


def ci_half(x):
    n = len(x)
    return stats.t.ppf(0.975, n - 1) * np.std(x, ddof=1) / math.sqrt(n) if n > 1 else 0.0


def expected_row(rows):
    col = lambda name: np.array([float(r[name]) for r in rows])
    out = {"trials": len(rows), "success_rate": col("success").mean()}
    for m in METRICS:
        x = col(m)
        h = ci_half(x)
        out.update({m + "_mean": x.mean(), m + "_median": np.median(x), m + "_rmse": math.sqrt(np.mean(x * x)),
                    m + "_std": np.std(x, ddof=1) if len(x) > 1 else 0.0,
                    m + "_ci95_lo": x.mean() - h, m + "_ci95_hi": x.mean() + h})
    for e in ERRORS:
        x = col(e)
        out["bias_" + e] = x.mean()
        out["bias_" + e + "_ci95"] = ci_half(x)
    var = lambda e: np.var(col(e), ddof=1) if len(rows) > 1 else 0.0
    cov_rot = sum(var(e) for e in ERRORS[:3])
    cov_trans = sum(var(e) for e in ERRORS[3:])
    crlb_rot, crlb_trans = col("crlb_rot_trace").mean(), col("crlb_trans_trace").mean()
    out.update({"cov_rot_trace": cov_rot, "cov_trans_trace": cov_trans, "crlb_rot_trace": crlb_rot,
                "crlb_trans_trace": crlb_trans,
                "efficiency_rot": crlb_rot / cov_rot if cov_rot > 0 else float("nan"),
                "efficiency_trans": crlb_trans / cov_trans if cov_trans > 0 else float("nan"),
                "f1_mean": col("f1").mean(), "precision_mean": col("precision").mean(),
                "recall_mean": col("recall").mean(), "threshold_mean": col("threshold_px").mean(),
                "threshold_std": np.std(col("threshold_px"), ddof=1) if len(rows) > 1 else 0.0,
                "iterations_mean": col("iterations").mean(), "init_ms_mean": col("init_ms").mean(), "refine_ms_mean": col("refine_ms").mean()})
    return out


def close(a, b):
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= 1e-6 * max(abs(a), abs(b)) + 1e-12


def main():
    folder = sys.argv[1]
    results = list(csv.DictReader(open(folder + "/results.csv")))
    summary = list(csv.DictReader(open(folder + "/summary.csv")))
    groups = {}
    for r in results:
        groups.setdefault((r["cell"], r["config"]), []).append(r)
    problems = []
    if len(summary) != len(groups):
        problems.append(f"summary.csv has {len(summary)} rows, results.csv {len(groups)} groups")
    checked = 0
    for s in summary:
        rows = groups.get((s["cell"], s["config"]))
        if rows is None:
            problems.append(f"summary row {s['cell']}/{s['config']} has no results")
            continue
        for key, value in expected_row(rows).items():
            checked += 1
            if not close(float(s[key]), float(value)):
                problems.append(f"cell {s['cell']} {s['config']} {key}: summary {s[key]}, recomputed {value:.9g}")
    if checked == 0:
        problems.append("nothing was checked")
    for p in problems[:20]:
        print(p)
    print(f"check_summary: {checked} values checked, {len(problems)} disagree")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
