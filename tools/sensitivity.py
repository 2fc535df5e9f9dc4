#!/usr/bin/python3
"""Sensitivity study: for each claim of the paper that does not reproduce, the factors that could produce it.

  sensitivity.py --noisevo BIN --out DIR [--quick] [--seed S] [--jobs N] [--report FILE]

Three claims of the paper do not reproduce on the calibrated KITTI-like scene (docs/reproduction.md). For each, the
factors that could produce the paper's effect are varied one at a time around that scene
(scenarios/kitti_calibrated.yaml):

  A. "BA improves considerably on motion-only on KITTI" (+96% to +130% in translation): a VO-level study, since the
     KITTI metric accumulates the errors along the trajectory. Each condition is simulated (400 frames, 3 seeds),
     run with MSAC + motion-only and MSAC + BA (LIBVISO2 weights and the paper's classification, as the
     reproduction), and scored with the KITTI metric. Factors: feature tracks, the kind and size of the calibration
     bias, the noise tails, the depth distribution (up to 200 m on an open road), the motion per frame, the outlier
     rate and structure (including repetitive-texture mismatches along the epipolar line), and the protocol
     (LIBVISO2 weights, inlier classification).
  B. "ERODE fails at large motion": pair-level, scenarios/sweeps/sensitivity_motion.yaml (0.1-3 m and 0-15 degrees
     per frame, 6% and 30% outliers), every initialiser raw and after the same BA.
  C. "MSAC and AC-RANSAC are the best initialisers": the same motion sweep, and
     scenarios/sweeps/sensitivity_initialisers.yaml (noise tails x outlier kind), every initialiser raw and after BA.

Writes DIR/sensitivity.json (every number), DIR/figures/sensitivity_*.png and, with --report, a Markdown section.
tools/reproduce.py runs it as its section 8. --quick: 1 seed, 40 frames, 6 trials per cell (a smoke run).
"""
import argparse
import concurrent.futures
import copy
import json
import math
import os
import re
import shutil
import subprocess
import sys

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paper_numbers import PAPER_BA_MIN, PAPER_BA_MSAC, add_study_arguments  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, ".."))
# A pair "fails" grossly when its rotation error is over 0.5 degrees or its translation error over 20% of the step.
FAIL_ROT_DEG, FAIL_TRANS_PERCENT = 0.5, 20.0
INITS = ["ransac", "msac", "mlesac", "amlesac", "acransac", "erode"]
# The comparisons after refinement: raw, BA with each initialiser's own cost (the paper's), the same least-squares
# BA for every initialiser (--refine-cost squared).
REFS = ("none", "ba", "ba(squared)")


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("sensitivity: %s failed (exit %d): %s" % (" ".join(cmd), p.returncode, p.stderr.strip()))
    return p.stdout


def set_path(d, path, value):
    keys = path.split(".")
    for k in keys[:-1]:
        d = d.setdefault(k, {})
    if value is None:
        d.pop(keys[-1], None)
    else:
        d[keys[-1]] = value


# Claim A's conditions: (factor, label, {dotted key: value, None removes the key}[, VO options]), one factor at a
# time. The VO options default to the reproduction's protocol: LIBVISO2 weights, the paper's classification.
PROTOCOL = {"weights": "viso2", "classification": "paper"}
CONDITIONS = [
    ("base", "kitti_calibrated", {}),
    ("tracks", "off: every pair an independent draw", {"tracks": None}),
    ("tracks", "mean length 10 frames", {"tracks.mean_length": 10}),
    ("tracks", "mean length 20 frames", {"tracks.mean_length": 20}),
    ("bias", "none (exact calibration)", {"calibration_bias": None}),
    ("bias", "k1 -0.01 (5 px at the corners)", {"calibration_bias.k1": -0.01}),
    ("bias", "yaw 0.05 deg (0.63 px of disparity)", {"calibration_bias.right_rotation_deg": [0.0239, 0.05, -0.0442]}),
    ("bias", "baseline +1% (5.4 mm)", {"calibration_bias.baseline_m": 0.0054}),
    ("bias", "stress: k1 -0.08, yaw 0.02 deg (kitti_border_bias)",
     {"calibration_bias": {"k1": -0.08, "right_rotation_deg": [0, 0.02, 0]}}),
    ("noise", "Gaussian 0.31 px (no tails)", {"noise": {"distribution": "gaussian", "sigma_px": 0.3109}}),
    ("noise", "Laplace 0.5 px", {"noise": {"distribution": "laplace", "sigma_px": 0.5}}),
    ("noise", "Student-t nu = 3, 0.5 px", {"noise": {"distribution": "student_t", "sigma_px": 0.5, "student_t_dof": 3}}),
    ("depth", "max 30 m", {"scene.max_depth_m": 30}),
    ("depth", "max 100 m, facades at 20 m", {"scene.max_depth_m": 100, "scene.left_facade_m": 20,
                                             "scene.right_facade_m": 20}),
    ("depth", "open road: max 200 m, facades at 50 m", {"scene.max_depth_m": 200, "scene.left_facade_m": 50,
                                                        "scene.right_facade_m": 50}),
    ("motion", "0.5 m per frame", {"trajectory.speed_mps": 5}),
    ("motion", "2 m per frame", {"trajectory.speed_mps": 20}),
    ("motion", "3 m per frame", {"trajectory.speed_mps": 30}),
    ("outliers", "6% uniform (the measured stereo rate)", {"outliers.rate": 0.06, "outliers.weights": {"uniform": 1}}),
    ("outliers", "30% wrong disparities (epipolar mismatches)", {"outliers.weights": {"wrong_disparity": 1}}),
    ("outliers", "50%, the same mix", {"outliers.rate": 0.5}),
    ("protocol", "no LIBVISO2 weights", {}, {"weights": "none"}),
    ("protocol", "two-view classification", {}, {"classification": "two_view"}),
    ("protocol", "neither (noisevo's defaults)", {}, {"weights": "none", "classification": "two_view"}),
    ("protocol", "kitti_like's scene (Gaussian 0.5 px, 30% uniform, exact calibration, no tracks), defaults",
     {"noise": {"distribution": "gaussian", "sigma_px": 0.5}, "outliers": {"rate": 0.3, "weights": {"uniform": 1}},
      "calibration_bias": None, "tracks": None}, {"weights": "none", "classification": "two_view"}),
]


def improvement(motion, ref):
    return 100.0 * (motion / ref - 1.0) if ref > 0 else float("nan")


def ba_study(nv, out, quick, seed, jobs):
    base = yaml.safe_load(open(os.path.join(ROOT, "scenarios", "kitti_calibrated.yaml")))
    frames = 40 if quick else 400
    seeds = [seed] if quick else [seed, seed + 1, seed + 2]
    lengths = "4,8,16" if quick else "paper"
    tasks = []
    for i, (factor, label, changes, *flags) in enumerate(CONDITIONS):
        for s in seeds:
            sc = copy.deepcopy(base)
            sc["name"] = "sensitivity_%02d" % i
            sc["seed"] = s
            sc["trajectory"]["frames"] = frames
            for k, v in changes.items():
                set_path(sc, k, copy.deepcopy(v))
            tasks.append((i, s, sc, dict(PROTOCOL, **(flags[0] if flags else {}))))

    def do(task):
        i, s, sc, flags = task
        d = os.path.join(out, "vo", "c%02d_s%d" % (i, s))
        os.makedirs(d, exist_ok=True)
        path = os.path.join(d, "scenario.yaml")
        text = yaml.safe_dump(sc, sort_keys=False) + "# lengths: %s, VO options: %s\n" % (lengths, flags)
        done = os.path.join(d, "result.json")
        # A finished condition is kept: rerunning the study redoes only what changed (or never finished).
        if os.path.exists(done) and os.path.exists(path) and open(path).read() == text:
            return i, s, json.load(open(done))
        open(path, "w").write(text)
        seq = os.path.join(d, "sequence")
        run([nv, "simulate", path, "--out", seq])
        r = {}
        for refine in ("motion", "ba"):
            est = os.path.join(d, refine + ".txt")
            run([nv, "vo", "--sequence", seq, "--init", "msac", "--refine", refine, "--classification",
                 flags["classification"], "--weights", flags["weights"], "--protocol", "paper_noise",
                 "--seed", str(s), "--out", est])
            ev = json.loads(run([nv, "evaluate", "--gt", os.path.join(seq, "poses.txt"), "--est", est,
                                 "--lengths", lengths]))
            r[refine] = (ev["t_err_percent"], ev["r_err_deg_per_m"])
        shutil.rmtree(seq)  # the matches are large; the scenario file remakes them
        json.dump(r, open(done + ".tmp", "w"))
        os.replace(done + ".tmp", done)
        return i, s, r

    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        done = list(pool.map(do, tasks))
    rows = []
    for i, (factor, label, changes, *flags) in enumerate(CONDITIONS):
        per = [r for j, _, r in done if j == i]
        gt = [improvement(r["motion"][0], r["ba"][0]) for r in per]
        gr = [improvement(r["motion"][1], r["ba"][1]) for r in per]
        rows.append({"factor": factor, "condition": label, "changes": changes,
                     "options": dict(PROTOCOL, **(flags[0] if flags else {})), "seeds": len(per),
                     "t_motion": sum(r["motion"][0] for r in per) / len(per),
                     "t_ba": sum(r["ba"][0] for r in per) / len(per),
                     "r_motion": sum(r["motion"][1] for r in per) / len(per),
                     "r_ba": sum(r["ba"][1] for r in per) / len(per),
                     "gain_t": sum(gt) / len(gt), "gain_t_min": min(gt), "gain_t_max": max(gt),
                     "gain_r": sum(gr) / len(gr), "gain_r_min": min(gr), "gain_r_max": max(gr)})
    return {"frames": frames, "seeds": seeds, "lengths": lengths, "rows": rows}


def run_sweep(nv, out, name, quick, jobs):
    text = open(os.path.join(ROOT, "scenarios", "sweeps", name + ".yaml")).read()
    text = text.replace("base: ../kitti_calibrated.yaml",
                        "base: " + os.path.join(ROOT, "scenarios", "kitti_calibrated.yaml"))
    if quick:
        text = re.sub(r"^trials: \d+", "trials: 6", text, flags=re.M)
    os.makedirs(os.path.join(out, "sweeps"), exist_ok=True)
    path = os.path.join(out, "sweeps", name + ".yaml")
    open(path, "w").write(text)
    sdir = os.path.join(out, "sweeps", name)
    if os.path.exists(os.path.join(sdir, "sweep.yaml")) and open(os.path.join(sdir, "sweep.yaml")).read() != text:
        shutil.rmtree(sdir)
    run([nv, "sweep", path, "--out", sdir, "--threads", str(jobs)])
    return sdir


def cell_stats(sdir, axes):
    """Per (cell, configuration): mean translation error (mm) and its 95% CI, rotation error and F1, as the sweep's
    summary.csv computed them (Student-t over the trials, the C++ Describe: one implementation), and the
    gross-failure rate, this study's own definition (FAIL_ROT_DEG, FAIL_TRANS_PERCENT), from results.csv."""
    import pandas as pd
    summary = pd.read_csv(os.path.join(sdir, "summary.csv"))
    results = pd.read_csv(os.path.join(sdir, "results.csv"))
    for d in (summary, results):
        d["config"] = d["config"].str.replace(":paper", "", regex=False)
    results["fail"] = ((results["rot_err_deg"] > FAIL_ROT_DEG) | (results["trans_err_percent"] > FAIL_TRANS_PERCENT)
                       | (results["success"] == 0))
    fail = results.groupby(axes + ["config"], sort=False)["fail"].mean()
    out = []
    for _, row in summary.iterrows():
        key = tuple(row[a] for a in axes + ["config"])
        n = int(row["trials"])
        half = 1e3 * (row["trans_err_m_ci95_hi"] - row["trans_err_m_mean"]) if n > 1 else float("inf")
        out.append(dict(zip(axes + ["config"], key), t_mm=1e3 * row["trans_err_m_mean"], t_half=half,
                        r_deg=row["rot_err_deg_mean"], fail=float(fail[key]), f1=row["f1_mean"], trials=n))
    return out


def winners(stats, axes, refine):
    """Per cell: the initialiser with the lowest mean translation error after `refine`, and those whose 95% CI
    overlaps the winner's (statistically tied)."""
    cells = {}
    for s in stats:
        init, ref = s["config"].split("/")
        if ref != refine:
            continue
        cells.setdefault(tuple(s[a] for a in axes), []).append((s["t_mm"], s["t_half"], init))
    res = []
    for cell, v in cells.items():
        v.sort()
        best = v[0]
        tied = [i for t, h, i in v if t - h <= best[0] + best[1]]
        res.append({"cell": list(cell), "winner": best[2], "tied": tied,
                    "errors_mm": {i: t for t, h, i in v}})
    return res


def erode_study(stats):
    axes = ["trajectory.speed_mps", "trajectory.yaw_rate_mean_deg_s", "outliers.rate"]
    by = {(s[axes[0]], s[axes[1]], s[axes[2]], s["config"]): s for s in stats}
    rows = []
    for (sp, yw, rate, cfg) in by:
        if cfg != "erode/none":
            continue
        e, m = by[(sp, yw, rate, "erode/none")], by[(sp, yw, rate, "msac/none")]
        eb, mb = by[(sp, yw, rate, "erode/ba")], by[(sp, yw, rate, "msac/ba")]
        es, ms = by[(sp, yw, rate, "erode/ba(squared)")], by[(sp, yw, rate, "msac/ba(squared)")]
        rows.append({"step_m": sp / 10.0, "yaw_deg": yw / 10.0, "rate": rate,
                     "erode_mm": e["t_mm"], "msac_mm": m["t_mm"], "ratio_raw": e["t_mm"] / m["t_mm"],
                     "erode_ba_mm": eb["t_mm"], "msac_ba_mm": mb["t_mm"], "ratio_ba": eb["t_mm"] / mb["t_mm"],
                     "erode_ls_mm": es["t_mm"], "msac_ls_mm": ms["t_mm"], "ratio_ls": es["t_mm"] / ms["t_mm"],
                     "erode_rot": e["r_deg"], "msac_rot": m["r_deg"],
                     "erode_fail": e["fail"], "msac_fail": m["fail"], "erode_ba_fail": eb["fail"],
                     "erode_ba_f1": eb["f1"], "msac_ba_f1": mb["f1"]})
    rows.sort(key=lambda r: (r["rate"], r["step_m"], r["yaw_deg"]))
    return rows


def figures(S, fig):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(fig, exist_ok=True)
    # A: BA's gain per condition.
    rows = S["ba"]["rows"]
    f, ax = plt.subplots(1, 2, figsize=(13, 0.32 * len(rows) + 1.5), sharey=True)
    colors = {"base": "black", "tracks": "tab:blue", "bias": "tab:red", "noise": "tab:green", "depth": "tab:brown",
              "motion": "tab:purple", "outliers": "tab:orange", "protocol": "tab:gray"}
    y = list(range(len(rows)))[::-1]
    for k, (key, lo, hi, paper) in enumerate((("gain_t", "gain_t_min", "gain_t_max", (PAPER_BA_MIN[0], PAPER_BA_MSAC[0])),
                                              ("gain_r", "gain_r_min", "gain_r_max", (PAPER_BA_MIN[1], PAPER_BA_MSAC[1])))):
        v = [r[key] for r in rows]
        err = [[r[key] - r[lo] for r in rows], [r[hi] - r[key] for r in rows]]
        ax[k].barh(y, v, xerr=err, color=[colors[r["factor"]] for r in rows], alpha=0.8)
        ax[k].axvspan(paper[0], paper[1], color="gray", alpha=0.25, label="the paper on KITTI (smallest to MSAC's)")
        ax[k].axvline(0, color="k", lw=0.8)
        ax[k].set_xlabel("BA's improvement over motion-only, %s (%%)" % ("translation" if k == 0 else "rotation"))
        ax[k].legend(fontsize=8, loc="lower right")
    ax[0].set_yticks(y)
    ax[0].set_yticklabels(["%s: %s" % (r["factor"], r["condition"]) for r in rows], fontsize=8)
    f.suptitle("Claim A: BA against motion-only (MSAC, KITTI metric), one factor at a time around kitti_calibrated",
               fontsize=10)
    f.tight_layout()
    f.savefig(os.path.join(fig, "sensitivity_ba.png"), dpi=110)
    plt.close(f)
    # B: ERODE / MSAC error against the step.
    rows = S["erode"]
    f, ax = plt.subplots(1, 2, figsize=(11, 5), sharey=True)
    for k, rate in enumerate(sorted({r["rate"] for r in rows})):
        for yaw in sorted({r["yaw_deg"] for r in rows}):
            rr = [r for r in rows if r["rate"] == rate and r["yaw_deg"] == yaw]
            line, = ax[k].plot([r["step_m"] for r in rr], [r["ratio_raw"] for r in rr], "o-", label="raw, yaw %g deg" % yaw)
            ax[k].plot([r["step_m"] for r in rr], [r["ratio_ls"] for r in rr], "s--", color=line.get_color(),
                       label="after the same BA, yaw %g deg" % yaw)
            ax[k].plot([r["step_m"] for r in rr], [r["ratio_ba"] for r in rr], "^:", color=line.get_color(), alpha=0.6,
                       label="after BA with its own cost, yaw %g deg" % yaw)
        ax[k].axhline(1, color="k", lw=0.8)
        ax[k].set_yscale("log")
        ax[k].set_xlabel("translation per frame (m)")
        ax[k].set_title("%.0f%% outliers" % (100 * rate), fontsize=9)
    ax[0].set_ylabel("ERODE / MSAC mean translation error")
    handles, labels = ax[1].get_legend_handles_labels()
    f.legend(handles, labels, loc="lower center", ncol=4, fontsize=7)
    f.suptitle("Claim B: ERODE against MSAC over the motion per frame (>1: ERODE worse)", fontsize=10)
    f.tight_layout(rect=(0, 0.17, 1, 1))
    f.savefig(os.path.join(fig, "sensitivity_erode.png"), dpi=110)
    plt.close(f)
    # C: every initialiser, raw and after BA, per cell of the noise x outlier sweep.
    st = S["init_stats"]
    noises = list(dict.fromkeys(s["noise"] for s in st))
    kinds = list(dict.fromkeys(s["outliers.weights"] for s in st))
    f, ax = plt.subplots(len(noises), len(kinds), figsize=(3.2 * len(kinds), 2.4 * len(noises)), squeeze=False)
    for i, n in enumerate(noises):
        for j, w in enumerate(kinds):
            a = ax[i][j]
            for off, ref, c, lab in ((-0.27, "none", "tab:blue", "raw"), (0, "ba", "tab:orange", "BA, own cost"),
                                     (0.27, "ba(squared)", "tab:green", "the same BA (least squares)")):
                v = {s["config"].split("/")[0]: s for s in st if s["noise"] == n and s["outliers.weights"] == w
                     and s["config"].endswith("/" + ref)}
                a.bar([x + off for x in range(len(INITS))], [v[m]["t_mm"] for m in INITS], width=0.27,
                      yerr=[v[m]["t_half"] for m in INITS], color=c, label=lab)
            a.set_xticks(range(len(INITS)))
            a.set_xticklabels(INITS, rotation=60, fontsize=7)
            a.set_yscale("log")
            a.set_title("%s, %s" % (short_noise(n), w.strip("{}").split(":")[0]), fontsize=8)
            if j == 0:
                a.set_ylabel("trans err (mm)", fontsize=8)
    ax[0][0].legend(fontsize=7)
    f.suptitle("Claim C: the initialisers, raw and after two-view BA (mean and 95% CI)", fontsize=10)
    f.tight_layout()
    f.savefig(os.path.join(fig, "sensitivity_initialisers.png"), dpi=110)
    plt.close(f)


def short_noise(label):
    m = re.search(r"distribution: (\w+)", label)
    return {"gaussian": "Gaussian 0.5", "laplace": "Laplace 0.5", "student_t": "Student-t 3",
            "gaussian_mixture": "KITTI mixture"}.get(m.group(1) if m else label, label)


def verdicts(S):
    """One short verdict per claim, for the claims table of docs/reproduction.md."""
    rows = S["ba"]["rows"]
    base = rows[0]
    reach = [r for r in rows if r["gain_t"] >= PAPER_BA_MIN[0]]
    best = max(rows, key=lambda r: r["gain_t"])
    a = ("BA's translation gain is %+.0f%% on kitti_calibrated (rotation %+.0f%%); over %d conditions it ranges "
         "%+.0f%% to %+.0f%% (largest: %s: %s)%s" % (
             base["gain_t"], base["gain_r"], len(rows), min(r["gain_t"] for r in rows), best["gain_t"], best["factor"],
             best["condition"],
             "; the paper's +96%% is reached with %s" % ", ".join("%s: %s" % (r["factor"], r["condition"]) for r in reach)
             if reach else "; none reaches the paper's +96%"))
    e = S["erode"]
    large = [r for r in e if r["step_m"] >= 2 and r["yaw_deg"] >= 10]
    small = [r for r in e if r["step_m"] <= 0.1]
    hi = [r for r in e if r["rate"] >= 0.3]
    span = lambda rows, k: "%.2f-%.2f" % (min(r[k] for r in rows), max(r[k] for r in rows))
    b = ("ERODE / MSAC raw error at >= 2 m and >= 10 deg per frame: %s (gross failures: ERODE up to %.0f%%, MSAC up "
         "to %.0f%%); at 0.1 m: %s; after the same least-squares BA: %s at >= 2 m, %s at 0.1 m; after BA with "
         "ERODE's own pseudo-Huber at 30%% outliers: %s" % (
             span(large, "ratio_raw"), 100 * max(r["erode_fail"] for r in large), 100 * max(r["msac_fail"] for r in large),
             span(small, "ratio_raw"), span(large, "ratio_ls"), span(small, "ratio_ls"), span(hi, "ratio_ba")))
    cnt = {}
    for name in ("motion", "init"):
        for ref in REFS:
            w = S["winners"][name][ref]
            cnt[(name, ref)] = (sum(x["winner"] in ("msac", "acransac") for x in w),
                                sum(any(t in ("msac", "acransac") for t in x["tied"]) for x in w), len(w))
    tot = lambda ref, k: cnt[("motion", ref)][k] + cnt[("init", ref)][k]
    c = ("MSAC or AC-RANSAC has the lowest error in %d of %d cells raw, %d after BA with each initialiser's own cost "
         "and %d after the same least-squares BA (tied with the lowest within 95%% CIs: %d, %d and %d)" % (
             tot("none", 0), tot("none", 2), tot("ba", 0), tot("ba(squared)", 0), tot("none", 1), tot("ba", 1),
             tot("ba(squared)", 1)))
    win = {}
    for name in ("motion", "init"):
        for ref in REFS:
            for x in S["winners"][name][ref]:
                win.setdefault(ref, {}).setdefault(x["winner"], 0)
                win[ref][x["winner"]] += 1
    c += "; winners: " + "; ".join("%s %s" % ({"none": "raw", "ba": "own-cost BA", "ba(squared)": "same BA"}[ref], ", ".join(
        "%s %d" % kv for kv in sorted(win[ref].items(), key=lambda kv: -kv[1]))) for ref in REFS)
    return {"ba": a, "erode": b, "init": c, "winner_counts": win,
            "ba_reaches_paper": [r["factor"] + ": " + r["condition"] for r in reach]}


def study(nv, out, quick=False, seed=1, jobs=2, fig_dir=None):
    """Runs the study into `out`; figures into fig_dir (default out/figures)."""
    out = os.path.abspath(out)
    os.makedirs(out, exist_ok=True)
    S = {"quick": quick, "seed": seed}
    S["ba"] = ba_study(nv, out, quick, seed, jobs)
    motion = run_sweep(nv, out, "sensitivity_motion", quick, jobs)
    inits = run_sweep(nv, out, "sensitivity_initialisers", quick, jobs)
    maxes = ["trajectory.speed_mps", "trajectory.yaw_rate_mean_deg_s", "outliers.rate"]
    iaxes = ["noise", "outliers.weights"]
    mstats = cell_stats(motion, maxes)
    S["init_stats"] = cell_stats(inits, iaxes)
    S["motion_stats"] = mstats
    S["erode"] = erode_study(mstats)
    S["winners"] = {"motion": {r: winners(mstats, maxes, r) for r in REFS},
                    "init": {r: winners(S["init_stats"], iaxes, r) for r in REFS}}
    S["verdicts"] = verdicts(S)
    try:
        figures(S, fig_dir or os.path.join(out, "figures"))
    except Exception as e:  # figures are a convenience; the numbers are in sensitivity.json either way
        print("sensitivity: figures skipped: %s" % e, file=sys.stderr)
    json.dump(S, open(os.path.join(out, "sensitivity.json"), "w"), indent=1, default=float)
    return S


def report(S, rel, fig):
    """The Markdown lines of docs/reproduction.md's section 8; rel maps a path to one relative to the report."""
    L = ["\n## 8. Sensitivity: under which conditions each claim that does not reproduce holds\n",
         "`tools/sensitivity.py` (run by this report's command; alone: `tools/sensitivity.py --noisevo BIN --out DIR "
         "--report FILE`). One factor at a time around the calibrated KITTI-like scene "
         "(`scenarios/kitti_calibrated.yaml`). %s\n" % (
             "**Quick run**: 1 seed, 40 frames, 6 trials per cell; the verdicts below are a smoke test, not a result."
             if S["quick"] else "")]
    v = S["verdicts"]
    B = S["ba"]
    L.append("### A. BA against motion-only (KITTI)\n")
    L.append("VO level: each condition simulated with %d frames and seeds %s, MSAC + motion-only and MSAC + BA (LIBVISO2 "
             "weights, the paper's classification, unless the condition says otherwise), KITTI metric on the %s lengths; improvement 100·(A_motion/A_BA − 1), "
             "mean over the seeds [smallest, largest]. The paper: +96%% to +130%% in translation, +167%% to +256%% in "
             "rotation.\n" % (B["frames"], ", ".join(map(str, B["seeds"])), B["lengths"]))
    L.append("| factor | condition | t_err motion / BA (%) | r_err motion / BA (1e-3 deg/m) | gain, translation (%) | "
             "gain, rotation (%) |\n|---|---|---|---|---|---|")
    for r in B["rows"]:
        L.append("| %s | %s | %.3f / %.3f | %.2f / %.2f | %+.0f [%+.0f, %+.0f] | %+.0f [%+.0f, %+.0f] |" % (
            r["factor"], r["condition"], r["t_motion"], r["t_ba"], 1e3 * r["r_motion"], 1e3 * r["r_ba"], r["gain_t"],
            r["gain_t_min"], r["gain_t_max"], r["gain_r"], r["gain_r_min"], r["gain_r_max"]))
    L.append("\n![claim A](%s)\n" % rel(os.path.join(fig, "sensitivity_ba.png")))
    L.append("**Verdict.** %s.\n" % v["ba"])
    L.append("### B. ERODE at large motion\n")
    L.append("Pair level, `scenarios/sweeps/sensitivity_motion.yaml`: a constant motion per frame; mean translation "
             "error (mm) of ERODE and MSAC raw, after the same least-squares two-view BA on their inliers and after BA with "
             "ERODE's own pseudo-Huber cost (the paper's refinement of ERODE), and the share of gross failures "
             "(rotation error > %.1f° or translation error > %.0f%% of the step).\n" % (FAIL_ROT_DEG, FAIL_TRANS_PERCENT))
    L.append("| outliers | step (m) | yaw (deg) | ERODE raw | MSAC raw | ratio | ERODE fails | MSAC fails | ERODE, same BA | "
             "MSAC, same BA | ratio | ERODE + own-cost BA | ratio | inlier F1 ERODE / MSAC |\n"
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in S["erode"]:
        L.append("| %.2f | %.1f | %.0f | %.1f | %.1f | %.2f | %.0f%% | %.0f%% | %.1f | %.1f | %.2f | %.1f | %.1f | %.3f / %.3f |" % (
            r["rate"], r["step_m"], r["yaw_deg"], r["erode_mm"], r["msac_mm"], r["ratio_raw"], 100 * r["erode_fail"],
            100 * r["msac_fail"], r["erode_ls_mm"], r["msac_ls_mm"], r["ratio_ls"], r["erode_ba_mm"], r["ratio_ba"],
            r["erode_ba_f1"], r["msac_ba_f1"]))
    L.append("\n![claim B](%s)\n" % rel(os.path.join(fig, "sensitivity_erode.png")))
    L.append("**Verdict.** %s.\n" % v["erode"])
    L.append("### C. MSAC and AC-RANSAC as the best initialisers\n")
    L.append("The lowest mean translation error per cell, raw, after two-view BA with each initialiser's own cost "
             "(the paper's) and after the same least-squares BA on each initialiser's inliers (`refine_cost: squared`), "
             "and the initialisers statistically tied with it (95% CIs overlap). Noise tails × outlier kind "
             "(`scenarios/sweeps/sensitivity_initialisers.yaml`, 30% outliers):\n")
    L.append("| noise | outliers | best raw | tied raw | best, own-cost BA | tied | best, same BA | tied |\n"
             "|---|---|---|---|---|---|---|---|")
    W = S["winners"]["init"]
    for a, b, c in zip(W["none"], W["ba"], W["ba(squared)"]):
        L.append("| %s | %s | %s | %s | %s | %s | %s | %s |" % (
            short_noise(a["cell"][0]), a["cell"][1], a["winner"], ", ".join(a["tied"]), b["winner"], ", ".join(b["tied"]),
            c["winner"], ", ".join(c["tied"])))
    L.append("\nOver the motion sweep (5 of the initialisers; AMLESAC, 60 ms per pair, is left out there):\n")
    L.append("| outliers | best raw (cells) | best, own-cost BA | best, same BA |\n|---|---|---|---|")
    W = S["winners"]["motion"]
    for rate in sorted({x["cell"][2] for x in W["none"]}):
        cnt = lambda ref: ", ".join("%s %d" % (k, n) for k, n in sorted(
            {w["winner"]: sum(1 for x in W[ref] if x["cell"][2] == rate and x["winner"] == w["winner"])
             for w in W[ref] if w["cell"][2] == rate}.items(), key=lambda kv: -kv[1]))
        L.append("| %.2f | %s | %s | %s |" % (rate, cnt("none"), cnt("ba"), cnt("ba(squared)")))
    L.append("\n![claim C](%s)\n" % rel(os.path.join(fig, "sensitivity_initialisers.png")))
    L.append("**Verdict.** %s.\n" % v["init"])
    return L


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_study_arguments(ap)
    a = ap.parse_args()
    S = study(a.noisevo, a.out, a.quick, a.seed, a.jobs)
    if a.report:
        rel = lambda p: os.path.relpath(p, os.path.dirname(os.path.abspath(a.report)))
        open(a.report, "w").write("\n".join(report(S, rel, os.path.join(os.path.abspath(a.out), "figures"))) + "\n")
    for k in ("ba", "erode", "init"):
        print("sensitivity [%s] %s" % (k, S["verdicts"][k]))


if __name__ == "__main__":
    main()
