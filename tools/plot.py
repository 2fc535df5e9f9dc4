#!/usr/bin/python3
"""Figures from noisevo's outputs (PNG, matplotlib). Every figure has labelled axes with units.

  plot.py sweep SWEEP_DIR [--out DIR]          error vs swept value per configuration (95% CI bands), efficiency vs
                                               the Cramer-Rao bound, inlier F1; bars when the sweep has no axis
  plot.py costs [--out DIR]                    the paper's cost-function figure: RANSAC, MSAC, MLESAC, ERODE (b = 2)
                                               and least squares
  plot.py thresholds REPORT.json [--out DIR]   AC-RANSAC adaptive threshold per frame, mean +- sd (noisevo vo --report)
  plot.py trajectories GT.txt EST.txt... [--out DIR]   trajectories seen from above (x-z plane)
  plot.py border SEQUENCE_DIR [--out DIR]      reprojection error under the true motion against image column
                                               (the border-bias picture) and its histogram
  plot.py vdiff MATCHES.csv [--out DIR]        real feature noise: vL - vR of the stereo matches (noisevo stereo-stats
                                               --csv) against column and row, and its histogram with Gaussian and
                                               Laplace fits of the same robust scale

`plot.py SWEEP_DIR` is short for `plot.py sweep SWEEP_DIR`. Output defaults to DIR/figures for sweeps and sequences,
./figures otherwise. Needs python3-matplotlib and python3-numpy (scripts/setup.sh installs them).
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def save(fig, out, name):
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, name)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    print("wrote", path)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def number(text):
    try:
        return float(text)
    except ValueError:
        return None


def plot_sweep(folder, out):
    rows = read_csv(os.path.join(folder, "summary.csv"))
    if not rows:
        sys.exit("plot: %s has no summary rows" % folder)
    # The axes are the columns between `cell` and `config` (docs/sweeps.md: summary.csv is cell, the axes, config,
    # then the measured columns), never a measured column such as iterations_mean.
    columns = list(rows[0].keys())
    if "cell" not in columns or "config" not in columns or columns.index("config") < columns.index("cell"):
        sys.exit("plot: %s: summary.csv must begin with cell, the axes, config" % folder)
    axes = columns[columns.index("cell") + 1:columns.index("config")]
    configs = list(dict.fromkeys(r["config"] for r in rows))
    # A `unit: sequence` sweep (docs/sweeps.md) has the VO's metrics instead of the pair's.
    sequences = "kitti_t_err_percent_mean" in columns
    metrics = [("kitti_t_err_percent", "KITTI translation error (%)", 1.0),
               ("kitti_r_err_deg_per_m", "KITTI rotation error (deg/m)", 1.0),
               ("trans_err_mm_mean", "per-pair translation error (mm)", 1.0),
               ("ate_rmse_m", "ATE RMSE (m)", 1.0)] if sequences else \
        [("rot_err_deg", "rotation error (deg)", 1.0), ("trans_err_m", "translation error (mm)", 1e3)]
    extra = [] if sequences else [("efficiency_trans", "efficiency tr(CRLB)/tr(cov), translation", 1.0),
                                  ("f1_mean", "inlier F1", 1.0)]
    if not axes or all(len({r[a] for r in rows}) == 1 for a in axes):
        # No swept value: one bar per configuration.
        for key, label, scale in metrics:
            fig, ax = plt.subplots(figsize=(8, 4.5))
            means = [scale * float(next(r for r in rows if r["config"] == c)[key + "_mean"]) for c in configs]
            hi = [scale * float(next(r for r in rows if r["config"] == c)[key + "_ci95_hi"]) for c in configs]
            ax.bar(range(len(configs)), means, yerr=[h - m for h, m in zip(hi, means)], capsize=3, color="tab:blue")
            ax.set_xticks(range(len(configs)))
            ax.set_xticklabels(configs, rotation=45, ha="right", fontsize=8)
            ax.set_ylabel("mean " + label + ", 95% CI")
            save(fig, out, "bars_%s.png" % key)
        return
    for axis in axes:
        others = [a for a in axes if a != axis]
        groups = {}
        for r in rows:
            groups.setdefault(tuple(r[a] for a in others), []).append(r)
        for gkey, grows in groups.items():
            suffix = "".join("_%s=%s" % (a.split(".")[-1], v) for a, v in zip(others, gkey)).replace("/", "-")
            title = ", ".join("%s = %s" % (a, v) for a, v in zip(others, gkey))
            values = list(dict.fromkeys(r[axis] for r in grows))
            categorical = all(number(v) is None for v in values)  # e.g. a map per value: grouped bars
            for key, label, scale in metrics + extra:
                banded = key + "_mean" in grows[0]  # a metric with its mean and CI columns
                fig, ax = plt.subplots(figsize=(8, 5))
                if categorical:
                    width = 0.8 / len(configs)
                    for i, c in enumerate(configs):
                        rs = [next((r for r in grows if r["config"] == c and r[axis] == v), None) for v in values]
                        col = key + "_mean" if banded else key
                        y = [scale * float(r[col]) if r else np.nan for r in rs]
                        err = [scale * float(r[key + "_ci95_hi"]) - yi if r and banded else 0 for r, yi in zip(rs, y)]
                        ax.bar(np.arange(len(values)) + (i - (len(configs) - 1) / 2) * width, y, width, yerr=err,
                               capsize=2, label=c)
                    ax.set_xticks(range(len(values)))
                    ax.set_xticklabels([v if len(v) < 40 else v[:37] + "..." for v in values], fontsize=7)
                    ax.set_xlabel(axis)
                    ax.set_ylabel(("mean " if banded else "") + label + (", 95% CI" if banded else ""))
                    if title:
                        ax.set_title(title, fontsize=9)
                    ax.legend(fontsize=7, ncol=2)
                    ax.grid(alpha=0.3, axis="y")
                    save(fig, out, "%s_vs_%s%s.png" % (key.replace("_mean", ""), axis.split(".")[-1], suffix))
                    continue
                for c in configs:
                    pts = sorted((number(r[axis]), r) for r in grows if r["config"] == c and number(r[axis]) is not None)
                    if not pts:
                        continue
                    x = [p[0] for p in pts]
                    if not banded:
                        y = [scale * float(p[1][key]) for p in pts]
                        ax.plot(x, y, marker="o", label=c)
                    else:
                        y = [scale * float(p[1][key + "_mean"]) for p in pts]
                        lo = [scale * float(p[1][key + "_ci95_lo"]) for p in pts]
                        hi = [scale * float(p[1][key + "_ci95_hi"]) for p in pts]
                        line, = ax.plot(x, y, marker="o", label=c)
                        ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.15)
                ax.set_xlabel(axis)
                ax.set_ylabel(("mean " if banded else "") + label + (" (95% CI band)" if banded else ""))
                if banded:
                    ax.set_yscale("log")
                if key.startswith("efficiency"):
                    ax.axhline(1.0, color="k", lw=0.8, ls="--")
                    ax.set_ylim(0, 1.1)
                if title:
                    ax.set_title(title, fontsize=9)
                ax.legend(fontsize=7, ncol=2)
                ax.grid(alpha=0.3)
                save(fig, out, "%s_vs_%s%s.png" % (key.replace("_mean", ""), axis.split(".")[-1], suffix))


def plot_costs(out):
    e = np.linspace(-6, 6, 1201)
    s = e * e
    T, b = 2.0, 2.0
    gamma, sigma, nu = 0.5, 1.0, 50.0  # MLESAC shape in one dimension, for illustration
    mlesac = -np.log(gamma * np.exp(-s / (2 * sigma ** 2)) / math.sqrt(2 * math.pi * sigma ** 2) + (1 - gamma) / nu)
    mlesac -= mlesac.min()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(e, np.where(s < T * T, 0.0, 1.0), label="RANSAC (T = 2)")
    ax.plot(e, np.minimum(s, T * T), label="MSAC (T = 2)")
    ax.plot(e, mlesac, label="MLESAC (gamma = 0.5, sigma = 1, nu = 50)")
    ax.plot(e, 2 * b * b * (np.sqrt(1 + s / (b * b)) - 1), label="ERODE pseudo-Huber (b = 2)")
    ax.plot(e, s, "k--", lw=0.8, label="least squares")
    ax.set_ylim(0, 12)
    ax.set_xlabel("residual e (px)")
    ax.set_ylabel("cost rho(e)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, out, "cost_functions.png")


def plot_thresholds(report, out):
    d = json.load(open(report))
    pairs = [p for p in d["pairs"] if "threshold_px" in p]
    if not pairs:
        sys.exit("plot: %s has no thresholds" % report)
    k = [p["pair"] for p in pairs]
    t = np.array([p["threshold_px"] for p in pairs])
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(k, t, ".", color="tab:blue", label="threshold per frame")
    for y, ls in ((t.mean(), "-"), (t.mean() + t.std(), "--"), (t.mean() - t.std(), "--")):
        ax.axhline(y, color="tab:blue", ls=ls, lw=1)
    ax.set_xlabel("frame")
    ax.set_ylabel("%s threshold (px)" % d.get("init", ""))
    ax.set_title("mean %.3f px, sd %.3f px" % (t.mean(), t.std()), fontsize=9)
    ax.grid(alpha=0.3)
    save(fig, out, "thresholds_%s.png" % os.path.splitext(os.path.basename(report))[0])


def read_positions_xz(path):
    """The (x, z) of each pose of a KITTI poses file: a trajectory seen from above."""
    xs = []
    for line in open(path):
        if line.strip() and not line.lstrip().startswith("#"):
            v = [float(x) for x in line.split()]
            xs.append((v[3], v[11]))
    return np.array(xs)


def plot_trajectories(files, out):
    fig, ax = plt.subplots(figsize=(6.5, 6.5))
    for i, f in enumerate(files):
        p = read_positions_xz(f)
        ax.plot(p[:, 0], p[:, 1], "k-" if i == 0 else "-", lw=1.5 if i == 0 else 1,
                label=("ground truth: " if i == 0 else "") + os.path.basename(f))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_aspect("equal", "datalim")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, out, "trajectories.png")


def read_calib(path):
    rows = {}
    for line in open(path):
        if ":" in line:
            k, v = line.split(":", 1)
            rows[k.strip()] = [float(x) for x in v.split()]
    f, cx, cy = rows["P0"][0], rows["P0"][2], rows["P0"][6]
    return f, cx, cy, -rows["P1"][3] / rows["P1"][0]


def read_poses(path):
    """Every pose of a KITTI poses file as a 4x4 world_from_cam."""
    poses = []
    for line in open(path):
        if line.strip() and not line.lstrip().startswith("#"):
            T = np.eye(4)
            T[:3] = np.array([float(x) for x in line.split()]).reshape(3, 4)
            poses.append(T)
    return poses


def noisevo_module():
    """The noisevo Python module: importable as is (PYTHONPATH), or the one the quickstart builds
    (build/release/python beside this checkout)."""
    try:
        import noisevo
    except ImportError:
        sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "release", "python"))
        import noisevo
    return noisevo


def two_view_residuals(seq, poses=None, inliers_only=True):
    """The two-view residual (docs/geometry.md) of every row of SEQ/matches under the motion of `poses` (default
    SEQ/poses.txt, the truth): each row's point fitted to both views with the motion fixed, by the library's own
    RefinePointTwoView (noisevo.two_view_residuals). Returns a dict of per-row arrays: pair, row (its index among
    the pair's rows read), ul and v (current), ul_prev and v_prev, disparity (previous), point (n x 3: the fitted
    point in frame k-1), residual (n x 6: prev uL, uR, v, then curr uL, uR, v; measured minus projected). Rows
    without a point (a non-positive disparity, a point behind a camera) are left out; inliers_only keeps the rows
    whose `inlier` column is 1 (real matches have none: every row)."""
    noisevo = noisevo_module()
    f, cx, cy, B = read_calib(os.path.join(seq, "calib.txt"))
    rig = {"f": f, "cx": cx, "cy": cy, "baseline": B}
    if poses is None:
        poses = read_poses(os.path.join(seq, "poses.txt"))
    out = {"pair": [], "row": [], "ul": [], "v": [], "ul_prev": [], "v_prev": [], "disparity": [], "residual": [],
           "point": []}
    for k in range(1, len(poses)):
        path = os.path.join(seq, "matches", "%06d.csv" % k)
        if not os.path.exists(path):
            continue
        rows = [r for r in read_csv(path) if not inliers_only or r.get("inlier", "1") == "1"]
        if not rows:
            continue
        z = np.array([[float(r[c]) for c in ("ul_prev", "ur_prev", "v_prev", "ul", "ur", "v")] for r in rows])
        res = noisevo.two_view_residuals(z, rig, np.linalg.inv(poses[k]) @ poses[k - 1])
        ok = res["ok"]
        out["pair"].append(np.full(ok.sum(), k))
        out["row"].append(np.flatnonzero(ok))
        out["point"].append(res["point"][ok])
        out["ul"].append(z[ok, 3])
        out["v"].append(z[ok, 5])
        out["ul_prev"].append(z[ok, 0])
        out["v_prev"].append(z[ok, 2])
        out["disparity"].append(z[ok, 0] - z[ok, 1])
        out["residual"].append(res["residual"][ok])
    if not out["pair"]:
        return {k: np.zeros((0, 6) if k == "residual" else (0, 3) if k == "point" else 0) for k in out}
    return {k: np.concatenate(v) for k, v in out.items()}


def plot_border(seq, out):
    """The two-view residual under the true motion (docs/geometry.md), inliers, against the current uL."""
    f, cx, cy, B = read_calib(os.path.join(seq, "calib.txt"))
    res = two_view_residuals(seq)
    u, e = res["ul"], np.linalg.norm(res["residual"], axis=1)
    width = 2 * cx
    bins = np.linspace(0, width, 21)
    idx = np.digitize(u, bins) - 1
    centres = 0.5 * (bins[1:] + bins[:-1])
    means = [e[idx == i].mean() if np.any(idx == i) else np.nan for i in range(20)]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    ax[0].plot(u, e, ",", alpha=0.3, color="tab:gray")
    ax[0].plot(centres, means, "o-", color="tab:red", label="mean per 5% of columns")
    ax[0].set_xlabel("image column uL (px)")
    ax[0].set_ylabel("reprojection error under the true motion (px)")
    ax[0].set_ylim(0, np.percentile(e, 99.5))
    ax[0].legend(fontsize=8)
    ax[0].grid(alpha=0.3)
    ax[1].hist(e, bins=80, range=(0, np.percentile(e, 99.5)), color="tab:blue")
    ax[1].set_xlabel("reprojection error under the true motion (px)")
    ax[1].set_ylabel("rows")
    save(fig, out, "border_%s.png" % os.path.basename(os.path.normpath(seq)))


def plot_vdiff(path, out):
    r = read_csv(path)
    u = np.array([float(x["ul"]) for x in r])
    v = np.array([float(x["vl"]) for x in r])
    d = np.array([float(x["dv"]) for x in r])
    core = np.abs(d) < 5
    med = np.median(d[core])
    s = 1.4826 * np.median(np.abs(d[core] - med))
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    for a, x, name in ((ax[0], u, "image column uL (px)"), (ax[1], v, "image row vL (px)")):
        a.plot(x[core], d[core], ".", ms=2, alpha=0.5)
        bins = np.linspace(x.min(), x.max(), 9)
        idx = np.digitize(x, bins) - 1
        c = 0.5 * (bins[1:] + bins[:-1])
        a.plot(c, [np.median(d[core & (idx == i)]) if np.any(core & (idx == i)) else np.nan for i in range(8)], "o-",
               color="tab:red", label="median per bin")
        a.set_xlabel(name)
        a.set_ylabel("vL - vR (px)")
        a.set_ylim(-5, 5)
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    h = ax[2]
    h.hist(d[core], bins=100, range=(-5, 5), density=True, color="tab:blue", alpha=0.7, label="measured (|dv| < 5 px)")
    x = np.linspace(-5, 5, 400)
    h.plot(x, np.exp(-0.5 * ((x - med) / s) ** 2) / (s * math.sqrt(2 * math.pi)), "k--", label="Gaussian, robust sigma")
    b = np.median(np.abs(d[core] - med)) / math.log(2)  # Laplace with the same MAD: MAD = b ln 2
    h.plot(x, np.exp(-np.abs(x - med) / b) / (2 * b), "g-", label="Laplace, same MAD")
    h.set_yscale("log")
    h.set_ylim(1e-3, None)
    h.set_xlabel("vL - vR (px)")
    h.set_ylabel("density")
    h.set_title("median %.2f px, robust sigma %.2f px, %d matches" % (med, s, core.sum()), fontsize=9)
    h.legend(fontsize=8)
    save(fig, out, "vdiff_%s.png" % os.path.splitext(os.path.basename(path))[0])


def main():
    argv = sys.argv[1:]
    if argv and argv[0] not in ("sweep", "costs", "thresholds", "trajectories", "border", "vdiff", "-h", "--help"):
        argv = ["sweep"] + argv
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=["sweep", "costs", "thresholds", "trajectories", "border", "vdiff"])
    p.add_argument("inputs", nargs="*")
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    need = {"sweep": 1, "thresholds": 1, "border": 1, "trajectories": 2, "costs": 0, "vdiff": 1}[a.what]
    if len(a.inputs) < need:
        p.error("%s needs %d input(s)" % (a.what, need))
    for f in a.inputs:
        if not os.path.exists(f):
            print("plot: %s: no such file or folder" % f, file=sys.stderr)
            sys.exit(2)
    if a.what == "sweep":
        plot_sweep(a.inputs[0], a.out or os.path.join(a.inputs[0], "figures"))
    elif a.what == "costs":
        plot_costs(a.out or "figures")
    elif a.what == "thresholds":
        plot_thresholds(a.inputs[0], a.out or "figures")
    elif a.what == "trajectories":
        plot_trajectories(a.inputs, a.out or "figures")
    elif a.what == "vdiff":
        plot_vdiff(a.inputs[0], a.out or "figures")
    else:
        plot_border(a.inputs[0], a.out or os.path.join(a.inputs[0], "figures"))


if __name__ == "__main__":
    main()
