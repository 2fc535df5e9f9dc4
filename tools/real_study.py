#!/usr/bin/python3
"""The paper's study on real stereo sequences with ground truth (docs/real-sequences.md).

  real_study.py --noisevo BIN --kitti ROOT --out DIR [--seqs 06,01] [--doc docs/real-sequences.md] [--quick]
                [--seed S] [--jobs N]

For each KITTI sequence: the front end once (`noisevo matches`), then every initialiser x refinement, without and with
the LIBVISO2 weights, through `noisevo vo --sequence` on those matches. Every per-pair error is the library's
(noisevo.pair_errors on the pose files, checked against each run's report), with paired percentile-bootstrap 95% CIs
over pairs (the convention for real sequences, docs/evaluation.md#medians-and-confidence-intervals): comparisons of two
configurations resample the pairs jointly. Then the border effect under the ground-truth
motion, the experiments on where the LIBVISO2 weights' gain comes from (border rows dropped; near against far points),
and what the ground truth's own error can hold. Writes DIR/real_study.json (every number), DIR/figures/*.png and,
with --doc, the generated part of that markdown file (between its real_study markers). --quick: frames 0-10 and four
configurations, for the tests. Used by tools/reproduce.py (section 9 of docs/reproduction.md).
"""
import argparse
import concurrent.futures
import json
import os
import shutil
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot  # noqa: E402  (tools/plot.py: the two-view residual and the figures' helpers)

INITS = ["ransac", "msac", "mlesac", "amlesac", "acransac", "magsacpp", "erode", "viso2"]
REFINES = ["none", "motion", "ba", "ba_noise", "window", "window_noise"]  # window: K = 5, over the front end's tracks
BOOT = 4000
BORDER, CENTRE = (0.1, 0.9), (0.4, 0.6)  # outer 20% and central 20% of the columns, as the synthetic study's
# The synthetic verdicts beside each claim: docs/reproduction.md of 2026-12-17 (calibrated KITTI-like scene, 400
# frames). tools/reproduce.py replaces them with its own run's when it runs this study.
SYNTHETIC = {  # docs/reproduction.md's verdicts (2026-12-25, kitti_calibrated on 06's physical calibration)
    "ba_vs_motion": "not reproduced: +19.3% mean over the initialisers (+1.4 to +30.2%); 25 conditions: -25 to +84%",
    "ba_noise_vs_ba": "reproduced: AC-RANSAC 1.467% -> 0.758% t_err",
    "weights": "reproduced: t_err with/without 0.71 (motion), 0.65 (BA) at VO level",
    "initialisers": "not reproduced: ERODE 1.22%, MSAC 1.67%, AMLESAC 1.87% t_err (raw)",
    "erode": "not reproduced: ERODE/MSAC t_err 0.73 (Tsukuba-like: 6.44)",
    "border": "reproduced: border/centre 4.07 (the rows' border disparity error, 1.38 px, and noise growth)",
}


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("real_study: %s failed (exit %d): %s" % (" ".join(cmd), p.returncode, p.stderr.strip()))
    return p.stdout


def rel(poses):
    """curr_from_prev of each consecutive pair, 4x4."""
    return [np.linalg.inv(poses[k]) @ poses[k - 1] for k in range(1, len(poses))]


def pair_errors(gt, est):
    """Per pair: translation error (mm), rotation error (deg), and the step-length ratio |t_est| / |t_gt|: the
    library's own (noisevo.pair_errors, what `noisevo vo` reports)."""
    e = plot.noisevo_module().pair_errors(gt, est)
    return e["trans_mm"], e["rot_deg"], e["step_ratio"]


def boot_indices(n, seed):
    return np.random.default_rng(seed).integers(0, n, size=(BOOT, n))


def mean_ci(x, idx):
    """Mean and percentile-bootstrap 95% CI over the pairs."""
    m = x[idx].mean(axis=1)
    return [float(x.mean()), float(np.percentile(m, 2.5)), float(np.percentile(m, 97.5))]


def ratio_ci(a, b, idx):
    """mean(a) / mean(b), the pairs resampled jointly (a paired comparison)."""
    r = a[idx].mean(axis=1) / b[idx].mean(axis=1)
    return [float(a.mean() / b.mean()), float(np.percentile(r, 2.5)), float(np.percentile(r, 97.5))]


def verdict(ci):
    """A ratio (claimed-better over the other) and its CI: 'holds' when the CI lies wholly below 1."""
    if ci[2] < 1:
        return "holds"
    if ci[1] > 1:
        return "contradicted"
    return "not resolved"


def write_subset(src, dst, keep):
    """A copy of the matches folder SRC with only the rows keep(rows) selects (numpy boolean per row)."""
    if os.path.exists(dst):
        shutil.rmtree(dst)
    os.makedirs(os.path.join(dst, "matches"))
    for name in ("calib.txt", "poses.txt"):
        shutil.copy(os.path.join(src, name), os.path.join(dst, name))
    for name in sorted(os.listdir(os.path.join(src, "matches"))):
        lines = open(os.path.join(src, "matches", name)).read().splitlines()
        header, rows = lines[0], [l for l in lines[1:] if l.strip()]
        cols = header.split(",")
        values = np.array([[float(x) for x in l.split(",")] for l in rows]).reshape(-1, len(cols))
        mask = keep({c: values[:, i] for i, c in enumerate(cols)})
        with open(os.path.join(dst, "matches", name), "w") as f:
            f.write(header + "\n" + "".join(l + "\n" for l, m in zip(rows, mask) if m))


class Runner:
    def __init__(self, noisevo, out, seed, jobs):
        self.noisevo, self.out, self.seed, self.jobs = noisevo, out, seed, jobs

    def vo(self, folder, init, refine, weights, tag):
        est = os.path.join(self.out, "runs", "%s_%s_%s_%s.txt" % (tag, init, refine, weights))
        report = est[:-4] + ".json"
        run([self.noisevo, "vo", "--sequence", folder, "--init", init, "--refine", refine, "--weights", weights,
             "--protocol", "paper_noise", "--seed", str(self.seed), "--out", est, "--report", report])
        return est, json.load(open(report))

    def many(self, jobs):
        with concurrent.futures.ThreadPoolExecutor(self.jobs) as ex:
            return list(ex.map(lambda j: self.vo(*j), jobs))


def summarise(gt, est_path, report, idx):
    t, r, s = pair_errors(gt, plot.read_poses(est_path))
    a = report["against_truth"]
    # The report and the pose file it wrote describe the same run (a stale or mixed-up file shows here).
    if abs(a["trans_err_mm_mean"] - t.mean()) > 1e-3 or abs(a["rot_err_deg_mean"] - r.mean()) > 1e-5:
        sys.exit("real_study: %s: the report's per-pair errors %.6f mm, %.6f deg are not its poses' %.6f, %.6f"
                 % (est_path, a["trans_err_mm_mean"], a["rot_err_deg_mean"], t.mean(), r.mean()))
    return {"t": t, "r": r, "s": s, "trans_mm": mean_ci(t, idx), "rot_deg": mean_ci(r, idx),
            "step_ratio": mean_ci(s, idx), "kitti_t_err_percent": a["kitti_t_err_percent"],
            "kitti_r_err_deg_per_m": a["kitti_r_err_deg_per_m"], "failed": int(report["failed_pairs"]),
            "vo_trans_mm": a["trans_err_mm_mean"]}


def border_study(folder, poses, idx_seed, width):
    """The reprojection error under POSES (two-view point, nominal rig) against the current column."""
    res = plot.two_view_residuals(folder, poses=poses, inliers_only=False)
    e = np.linalg.norm(res["residual"], axis=1)
    u = res["ul"] / width
    pairs = np.unique(res["pair"])
    by_pair = {k: np.flatnonzero(res["pair"] == k) for k in pairs}
    border = (u < BORDER[0]) | (u > BORDER[1])
    centre = (u > CENTRE[0]) & (u < CENTRE[1])

    def ratios(rows):
        eb, ec = e[rows[border[rows]]], e[rows[centre[rows]]]
        cb, cc = eb[eb < 5], ec[ec < 5]
        return [np.median(eb) / np.median(ec), cb.mean() / cc.mean(), (eb > 2).mean() / max((ec > 2).mean(), 1e-9)]

    point = ratios(np.arange(len(e)))
    rng = np.random.default_rng(idx_seed)
    draws = []
    for _ in range(1000):  # the pairs resampled (rows of one pair are not independent)
        pick = rng.choice(pairs, size=len(pairs))
        draws.append(ratios(np.concatenate([by_pair[k] for k in pick])))
    draws = np.array(draws)
    names = ["median", "mean_below_5px", "rate_above_2px"]
    out = {n: [float(point[i]), float(np.percentile(draws[:, i], 2.5)), float(np.percentile(draws[:, i], 97.5))]
           for i, n in enumerate(names)}
    bins = np.linspace(0, 1, 11)
    b = np.clip(np.digitize(u, bins) - 1, 0, 9)
    out["by_tenth"] = [{"columns": "%d-%d%%" % (10 * i, 10 * i + 10), "rows": int((b == i).sum()),
                        "median_px": float(np.median(e[b == i])),
                        "rate_above_2px": float((e[b == i] > 2).mean()),
                        "signed_curr_ul_median_px": float(np.median(res["residual"][(b == i) & (e < 5), 3]))}
                       for i in range(10) if (b == i).any()]
    # At equal image motion: a border row moves faster (forward motion) and may be worse for that alone.
    flow = np.hypot(res["ul"] - res["ul_prev"], res["v"] - res["v_prev"])
    out["by_flow"] = []
    for lo, hi in ((0, 10), (10, 20), (20, 40), (40, 80)):
        m = (flow >= lo) & (flow < hi)
        nb, nc = int((m & border).sum()), int((m & centre).sum())
        out["by_flow"].append({"flow_px": "%d-%d" % (lo, hi), "border_rows": nb, "centre_rows": nc,
                               "border_median_px": float(np.median(e[m & border])) if nb else None,
                               "centre_median_px": float(np.median(e[m & centre])) if nc else None})
    out["rows"] = int(len(e))
    out["_u"], out["_e"] = u, e
    return out


def study_sequence(R, runner, root, seq, quick):
    out = runner.out
    folder = os.path.join(out, "matches_%s" % seq)
    cmd = [runner.noisevo, "matches", "--kitti", root, "--seq", seq, "--out", folder]
    if quick:
        cmd += ["--last", "10"]
    run(cmd)
    gt = plot.read_poses(os.path.join(folder, "poses.txt"))
    n = len(gt) - 1
    idx = boot_indices(n, runner.seed)
    f, cx, cy, B = plot.read_calib(os.path.join(folder, "calib.txt"))
    width = 2 * cx
    inits = ["msac", "acransac"] if quick else INITS
    refines = ["motion", "ba"] if quick else REFINES
    jobs = [(folder, i, r, w, seq) for i in inits for r in refines for w in ("none", "viso2")]
    S = {"pairs": n, "configs": {}}
    for (fo, i, r, w, _), (est, rep) in zip(jobs, runner.many(jobs)):
        S["configs"]["%s/%s/%s" % (i, r, w)] = summarise(gt, est, rep, idx)
    C = S["configs"]

    def cmp(a, b):
        return ratio_ci(C[a]["t"], C[b]["t"], idx)

    # The paper's claims, each a paired ratio of mean per-pair translation errors.
    S["ba_vs_motion"] = {i: cmp("%s/ba/none" % i, "%s/motion/none" % i) for i in inits}
    if "ba_noise" in refines:
        S["ba_noise_vs_ba"] = {i: cmp("%s/ba_noise/none" % i, "%s/ba/none" % i) for i in inits}
    if "window" in refines:  # the sliding window over the tracks (K = 5) against the pair's own refinement
        S["window_vs_ba"] = {i: cmp("%s/window/none" % i, "%s/ba/none" % i) for i in inits}
        S["window_noise_vs_ba_noise"] = {i: cmp("%s/window_noise/none" % i, "%s/ba_noise/none" % i) for i in inits}
    S["weights"] = {"%s/%s" % (i, r): cmp("%s/%s/viso2" % (i, r), "%s/%s/none" % (i, r))
                    for i in inits for r in refines}
    raw = "none" if "none" in refines else "motion"
    S["init_rank_raw"] = sorted(((C["%s/%s/none" % (i, raw)]["trans_mm"][0], i) for i in inits))
    S["init_rank_ba"] = sorted(((C["%s/ba/none" % i]["trans_mm"][0], i) for i in inits))

    # The border effect, under the ground-truth motion and under MSAC + BA's own.
    S["border_truth"] = border_study(folder, gt, runner.seed, width)
    S["border_estimate"] = border_study(folder, plot.read_poses(os.path.join(out, "runs", "%s_msac_ba_none.txt" % seq)),
                                        runner.seed, width)

    # Where the weights' gain comes from: MSAC + BA on subsets of the same rows.
    subsets = {
        "central_60pct": lambda c: (c["ul"] > 0.2 * width) & (c["ul"] < 0.8 * width) &
                                   (c["ul_prev"] > 0.2 * width) & (c["ul_prev"] < 0.8 * width),
        "outer_40pct": lambda c: (c["ul"] < 0.2 * width) | (c["ul"] > 0.8 * width),
        "near_half": lambda c: (c["ul_prev"] - c["ur_prev"]) >= np.median(c["ul_prev"] - c["ur_prev"]),
        "far_half": lambda c: (c["ul_prev"] - c["ur_prev"]) < np.median(c["ul_prev"] - c["ur_prev"]),
    }
    sub_jobs = []
    for name, keep in subsets.items():
        dst = os.path.join(out, "matches_%s_%s" % (seq, name))
        write_subset(folder, dst, keep)
        sub_jobs.append((dst, "msac", "ba", "none", "%s_%s" % (seq, name)))
    S["subsets"] = {}
    for (dst, i, r, w, tag), (est, rep) in zip(sub_jobs, runner.many(sub_jobs)):
        S["subsets"][tag.split("_", 1)[1]] = summarise(gt, est, rep, idx)
    full = C["msac/ba/none"]
    for name, v in S["subsets"].items():
        v["vs_all_rows"] = ratio_ci(v["t"], full["t"], idx)

    # The ground truth's own error: the shared step-length disagreement and the constant-rotation stretch.
    ratios = np.array([C[k]["step_ratio"][0] for k in C])
    S["step_ratio_all_configs"] = [float(ratios.min()), float(np.median(ratios)), float(ratios.max())]
    t_s = []
    for G, E in zip(rel(gt), rel(plot.read_poses(os.path.join(out, "runs", "%s_msac_ba_none.txt" % seq)))):
        t_s.append((E[:3, 3], G[:3, 3]))
    est_t, gt_t = np.array([a for a, _ in t_s]), np.array([b for _, b in t_s])
    scale = float((est_t * gt_t).sum() / (gt_t * gt_t).sum())
    S["msac_ba_scale"] = scale
    S["msac_ba_trans_mm_scale_removed"] = mean_ci(1000 * np.linalg.norm(est_t / scale - gt_t, axis=1), idx)
    rv = []
    for G in rel(gt):
        c = (np.trace(G[:3, :3]) - 1) / 2
        rv.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
    S["gt_rotation_deg"] = rv
    # The estimate's rotation error where the ground truth's rotation is constant (06: pairs 1-11) and elsewhere.
    r_ba = C["msac/ba/none"]["r"]
    S["rot_err_deg_pairs_1_11"] = mean_ci(r_ba[:11], boot_indices(11, runner.seed)) if n > 11 else None
    S["rot_err_deg_pairs_12_on"] = mean_ci(r_ba[11:], boot_indices(n - 11, runner.seed)) if n > 22 else None
    if "erode/none/none" in C:
        S["erode_vs_msac_raw"] = cmp("erode/none/none", "msac/none/none")
    S["twin"] = twin_predictions(runner, root, seq, quick)
    R[seq] = S
    return S


# The configurations the claims compare, run on the real frames and on their simulated twin (noisevo twin).
TWIN_CONFIGS = ("msac/none", "erode/none", "msac/motion", "msac/ba", "msac/ba_noise", "acransac/ba", "acransac/ba_noise",
                "msac/ba+viso2")


def twin_predictions(runner, root, seq, quick):
    """What the twin of the sequence (noisevo twin, docs/real-sequences.md#the-twin) predicts for each claim: the same
    ratios of mean per-pair translation errors, over the twin's trials (--quick: frames 0-10, 3 trials)."""
    dst = os.path.join(runner.out, "twin_%s" % seq)
    cmd = [runner.noisevo, "twin", "--kitti", root, "--seq", seq, "--out", dst, "--seed", str(runner.seed),
           "--threads", str(runner.jobs), "--trials", "3" if quick else "20", "--configs", ",".join(TWIN_CONFIGS)]
    if quick:
        cmd += ["--last", "10"]
    run(cmd)
    with open(os.path.join(dst, "twin.json")) as f:
        j = json.load(f)
    twin = {c: float(np.mean(v["twin_trans_err_mm"])) for c, v in j["configs"].items()}
    real = {c: v["real_trans_err_mm"] for c, v in j["configs"].items()}
    change = lambda a, b: twin[a] / twin[b] - 1
    return {"ba_vs_motion": change("msac/ba", "msac/motion"),
            "ba_noise_vs_ba": {"msac": change("msac/ba_noise", "msac/ba"), "acransac": change("acransac/ba_noise", "acransac/ba")},
            "weights": change("msac/ba+viso2", "msac/ba"),
            "acransac_vs_msac_ba": change("acransac/ba", "msac/ba"),
            "erode_vs_msac_raw": twin["erode/none"] / twin["msac/none"],
            "twin_over_real": {c: twin[c] / real[c] for c in twin},
            "border_disparity_px": j["calibration"]["border_disparity_px"], "trials": j["trials"]}


def strip(x):
    """The JSON-able part (no per-row arrays)."""
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if not k.startswith("_") and k not in ("t", "r", "s")}
    if isinstance(x, (list, tuple)):
        return [strip(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    return x


def figures(R, out):
    import matplotlib.pyplot as plt
    seqs = [s for s in R if isinstance(R[s], dict) and "border_truth" in R[s]]
    fig, ax = plt.subplots(1, len(seqs), figsize=(5.5 * len(seqs), 4), squeeze=False)
    for a, seq in zip(ax[0], seqs):
        for key, label, colour in (("border_truth", "ground-truth motion", "tab:red"),
                                   ("border_estimate", "MSAC + BA's motion", "tab:blue")):
            b = R[seq][key]
            u, e = b["_u"], b["_e"]
            bins = np.linspace(0, 1, 21)
            i = np.clip(np.digitize(u, bins) - 1, 0, 19)
            med = [np.median(e[i == j]) if (i == j).any() else np.nan for j in range(20)]
            if key == "border_truth":
                a.plot(u, e, ",", color="tab:gray", alpha=0.4)
            a.plot(0.5 * (bins[1:] + bins[:-1]), med, "o-", color=colour, label="median per 5%%, %s" % label)
        a.set_ylim(0, 4)
        a.set_xlabel("image column uL / width")
        a.set_ylabel("reprojection error (px)")
        a.set_title("KITTI %s: two-view residual against column" % seq, fontsize=9)
        a.legend(fontsize=7)
        a.grid(alpha=0.3)
    plot.save(fig, os.path.join(out, "figures"), "real_border.png")
    fig, ax = plt.subplots(1, len(seqs), figsize=(6 * len(seqs), 4.5), squeeze=False)
    for a, seq in zip(ax[0], seqs):
        C = R[seq]["configs"]
        names = sorted(C)
        m = [C[k]["trans_mm"][0] for k in names]
        lo = [C[k]["trans_mm"][0] - C[k]["trans_mm"][1] for k in names]
        hi = [C[k]["trans_mm"][2] - C[k]["trans_mm"][0] for k in names]
        a.errorbar(range(len(names)), m, yerr=[lo, hi], fmt="o", ms=3, capsize=2)
        a.set_xticks(range(len(names)))
        a.set_xticklabels(names, rotation=90, fontsize=5)
        a.set_ylabel("per-pair translation error (mm), bootstrap 95% CI")
        a.set_title("KITTI %s, %d pairs" % (seq, R[seq]["pairs"]), fontsize=9)
        a.grid(alpha=0.3)
    plot.save(fig, os.path.join(out, "figures"), "real_configs.png")


def fmt_ci(v, scale=1.0, digits=2):
    return "%.*f [%.*f, %.*f]" % (digits, scale * v[0], digits, scale * v[1], digits, scale * v[2])


def pct(v):
    """A ratio's CI as a percentage change."""
    return "%+.1f%% [%+.1f, %+.1f]" % tuple(100 * (x - 1) for x in v)


def claims(R, synthetic=None):
    """One row per claim: (claim, per-sequence verdict text, synthetic verdict, the twin's prediction)."""
    syn = dict(SYNTHETIC, **(synthetic or {}))
    seqs = [s for s in R if isinstance(R[s], dict) and "configs" in R[s]]
    rows = []

    def per_seq(fn):
        return "; ".join("%s: %s" % (s, fn(R[s])) for s in seqs)

    has_twin = seqs and all("twin" in R[s] for s in seqs)

    def twin(fn):
        return "; ".join("%s: %s" % (s, fn(R[s]["twin"])) for s in seqs) if has_twin else "-"

    sign = lambda x: "%+.1f%%" % (100 * x)

    def verdicts(d):
        v = [verdict(x) for x in d.values()]
        return "%d holds, %d contradicted, %d not resolved of %d" % (v.count("holds"), v.count("contradicted"),
                                                                    v.count("not resolved"), len(v))

    rows.append(("BA beats motion-only (paper: about +100% on KITTI)",
                 per_seq(lambda S: "%s; MSAC %s" % (verdicts(S["ba_vs_motion"]), pct(S["ba_vs_motion"]["msac"]))),
                 syn["ba_vs_motion"], twin(lambda T: "MSAC " + sign(T["ba_vs_motion"]))))
    if all("ba_noise_vs_ba" in R[s] for s in seqs):
        rows.append(("BA + inlier noise beats BA (paper: the best refinement on KITTI)",
                     per_seq(lambda S: "%s; MSAC %s, AC-RANSAC %s" % (
                         verdicts(S["ba_noise_vs_ba"]), pct(S["ba_noise_vs_ba"]["msac"]),
                         pct(S["ba_noise_vs_ba"]["acransac"]))), syn["ba_noise_vs_ba"],
                     twin(lambda T: "MSAC %s, AC-RANSAC %s" % (sign(T["ba_noise_vs_ba"]["msac"]),
                                                               sign(T["ba_noise_vs_ba"]["acransac"])))))
    rows.append(("the LIBVISO2 weights improve accuracy on KITTI",
                 per_seq(lambda S: "%s; MSAC + BA %s" % (verdicts(S["weights"]), pct(S["weights"]["msac/ba"]))),
                 syn["weights"], twin(lambda T: "MSAC + BA " + sign(T["weights"]))))
    rows.append(("MSAC and AC-RANSAC are the best initialisers",
                 per_seq(lambda S: "raw: %s; after BA: %s" % (
                     ", ".join("%s %.1f" % (i, m) for m, i in S["init_rank_raw"][:3]),
                     ", ".join("%s %.1f" % (i, m) for m, i in S["init_rank_ba"][:3]))) + " (mm a pair, best three)",
                 syn["initialisers"], twin(lambda T: "AC-RANSAC + BA / MSAC + BA " + sign(T["acransac_vs_msac_ba"]))))
    if all("erode_vs_msac_raw" in R[s] for s in seqs):
        rows.append(("ERODE fails at KITTI's large motion (no refinement)",
                     per_seq(lambda S: "ERODE / MSAC %s (%s)" % (
                         fmt_ci(S["erode_vs_msac_raw"]), verdict([1 / S["erode_vs_msac_raw"][i] for i in (0, 2, 1)]))),
                     syn["erode"], twin(lambda T: "ERODE / MSAC %.2f" % T["erode_vs_msac_raw"])))
    rows.append(("reprojection errors under the ground-truth motion grow toward the image borders",
                 per_seq(lambda S: "border/centre median %s" % fmt_ci(S["border_truth"]["median"])),
                 syn["border"], twin(lambda T: "fitted: a border disparity error of %.2g px" % T["border_disparity_px"])))
    return rows


def markdown(R, synthetic=None):
    seqs = [s for s in R if isinstance(R[s], dict) and "configs" in R[s]]
    L = ["| claim of the paper | on the real frames (ratio of mean per-pair translation errors, paired bootstrap 95% CI) "
         "| on synthetic data (docs/reproduction.md) | the real frames' twin predicts (noisevo twin, the same ratio over "
         "its trials) |", "|---|---|---|---|"]
    L += ["| %s | %s | %s | %s |" % r for r in claims(R, synthetic)]
    L.append("")
    for seq in seqs:
        S = R[seq]
        C = S["configs"]
        L += ["### KITTI %s: every configuration (%d pairs)" % (seq, S["pairs"]), "",
              "Per-pair errors against the ground truth (mean and bootstrap 95% CI), the KITTI metric at 1/8, 1/4 and "
              "1/2 of the path, the step-length ratio |t_est|/|t_gt| and the pairs that failed (constant velocity "
              "used).", "",
              "| init | refine | weights | translation (mm) | rotation (deg) | KITTI t_err (%) | r_err (deg/m) "
              "| step ratio | failed |", "|---|---|---|---|---|---|---|---|---|"]
        for k in sorted(C, key=lambda k: (INITS.index(k.split("/")[0]), REFINES.index(k.split("/")[1]), k)):
            i, r, w = k.split("/")
            c = C[k]
            L.append("| %s | %s | %s | %s | %s | %.2f | %.4f | %s | %d |" % (
                i, r, w, fmt_ci(c["trans_mm"], digits=1), fmt_ci(c["rot_deg"], digits=4), c["kitti_t_err_percent"],
                c["kitti_r_err_deg_per_m"], fmt_ci(c["step_ratio"], digits=4), c["failed"]))
        if "window_vs_ba" in S:
            L += ["", "The sliding window (K = 5, the front end's tracks) against the pair's refinement, per initialiser "
                  "(ratio of mean per-pair translation errors, paired bootstrap 95% CI; below 1: the window is better):", "",
                  "| init | window / ba | window_noise / ba_noise |", "|---|---|---|"]
            L += ["| %s | %s | %s |" % (i, fmt_ci(S["window_vs_ba"][i], digits=3),
                                       fmt_ci(S["window_noise_vs_ba_noise"][i], digits=3)) for i in S["window_vs_ba"]]
        b = S["border_truth"]
        L += ["", "Border effect (reprojection error of the two-view point under the ground-truth motion, every "
              "row; outer 20% of columns over the central 20%, pairs resampled):", "",
              "| statistic | under the ground truth | under MSAC + BA's motion |", "|---|---|---|"]
        for name, label in (("median", "median ratio"), ("mean_below_5px", "mean ratio, rows < 5 px"),
                            ("rate_above_2px", "rate of rows > 2 px, ratio")):
            L.append("| %s | %s | %s |" % (label, fmt_ci(b[name]), fmt_ci(S["border_estimate"][name])))
        L += ["", "| columns | rows | median (px) | > 2 px | signed current uL, median (px) |", "|---|---|---|---|---|"]
        L += ["| %s | %d | %.3f | %.1f%% | %+.3f |" % (t["columns"], t["rows"], t["median_px"],
                                                      100 * t["rate_above_2px"], t["signed_curr_ul_median_px"])
              for t in b["by_tenth"]]
        L += ["", "At equal image motion |z_curr - z_prev| (a border row moves faster under forward motion):", "",
              "| image motion (px) | border rows | border median (px) | centre rows | centre median (px) |",
              "|---|---|---|---|---|"]
        nan = lambda x: "-" if x is None else "%.3f" % x
        L += ["| %s | %d | %s | %d | %s |" % (t["flow_px"], t["border_rows"], nan(t["border_median_px"]),
                                            t["centre_rows"], nan(t["centre_median_px"])) for t in b["by_flow"]]
        L += ["", "Where the weights' gain comes from (MSAC + BA, no weights, on subsets of the same rows; ratio to "
              "all rows):", "", "| rows | translation (mm) | against all rows | step ratio |", "|---|---|---|---|"]
        L.append("| all | %s | | %s |" % (fmt_ci(C["msac/ba/none"]["trans_mm"], digits=1),
                                         fmt_ci(C["msac/ba/none"]["step_ratio"], digits=4)))
        L.append("| all, LIBVISO2 weights | %s | %s | %s |" % (
            fmt_ci(C["msac/ba/viso2"]["trans_mm"], digits=1), pct(S["weights"]["msac/ba"]),
            fmt_ci(C["msac/ba/viso2"]["step_ratio"], digits=4)))
        for name, v in S["subsets"].items():
            L.append("| %s | %s | %s | %s |" % (name.replace("_", " "), fmt_ci(v["trans_mm"], digits=1),
                                                 pct(v["vs_all_rows"]), fmt_ci(v["step_ratio"], digits=4)))
        g = np.array(S["gt_rotation_deg"])
        L += ["", "The ground truth's own error: every configuration's mean step ratio lies in %.4f..%.4f (median "
              "%.4f). With MSAC + BA's one best scale for the sequence (%.4f) divided out, its per-pair translation "
              "error is %s mm instead of %s. Ground-truth rotation per pair: %.4f..%.4f deg%s." % (
                  S["step_ratio_all_configs"][0], S["step_ratio_all_configs"][2], S["step_ratio_all_configs"][1],
                  S["msac_ba_scale"], fmt_ci(S["msac_ba_trans_mm_scale_removed"], digits=1),
                  fmt_ci(C["msac/ba/none"]["trans_mm"], digits=1), g.min(), g.max(),
                  "; pairs 1-11: %.5f +- %.5f deg (sd)" % (g[:11].mean(), g[:11].std()) if len(g) >= 11 else "")]
        if S.get("rot_err_deg_pairs_12_on"):
            L.append("MSAC + BA's rotation error: pairs 1-11 %s deg, pairs 12-%d %s deg." % (
                fmt_ci(S["rot_err_deg_pairs_1_11"], digits=4), S["pairs"], fmt_ci(S["rot_err_deg_pairs_12_on"], digits=4)))
        L.append("")
    return "\n".join(L)


def copy_figures(out, doc):
    """The study's figures beside the markdown file (DOC_DIR/figures), as the generated text names them."""
    dst = os.path.join(os.path.dirname(os.path.abspath(doc)), "figures")
    os.makedirs(dst, exist_ok=True)
    for name in ("real_border.png", "real_configs.png"):
        shutil.copy(os.path.join(out, "figures", name), os.path.join(dst, name))


def replace_between(path, text):
    begin, end = "<!-- real_study:begin -->", "<!-- real_study:end -->"
    doc = open(path).read()
    if begin not in doc or end not in doc:
        sys.exit("real_study: %s has no %s ... %s markers" % (path, begin, end))
    head, rest = doc.split(begin, 1)
    tail = rest.split(end, 1)[1]
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(head + begin + "\n" + text + "\n" + end + tail)
    os.replace(tmp, path)


def run_study(noisevo, root, out, seqs, seed=1, jobs=2, quick=False):
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    runner = Runner(noisevo, out, seed, jobs)
    R = {"seed": seed, "quick": quick}
    for seq in seqs:
        study_sequence(R, runner, root, seq, quick)
    figures(R, out)
    with open(os.path.join(out, "real_study.json.tmp"), "w") as f:
        json.dump(strip(R), f, indent=1)
    os.replace(os.path.join(out, "real_study.json.tmp"), os.path.join(out, "real_study.json"))
    return R


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--noisevo", required=True)
    ap.add_argument("--kitti", required=True, help="KITTI Odometry root with sequences/ and poses/")
    ap.add_argument("--out", required=True)
    ap.add_argument("--seqs", default="06,01")
    ap.add_argument("--doc", default=None, help="markdown file whose real_study markers receive the tables")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    if a.jobs < 1:
        ap.error("--jobs must be at least 1")
    R = run_study(a.noisevo, a.kitti, a.out, [s for s in a.seqs.split(",") if s], a.seed, a.jobs, a.quick)
    text = markdown(R)
    print(text)
    if a.doc:
        copy_figures(a.out, a.doc)
        replace_between(a.doc, "Written by `tools/real_study.py --seqs %s --seed %d` (figures copied to figures/ "
                        "beside this file: ![border](figures/real_border.png) ![configurations]"
                        "(figures/real_configs.png)).\n\n" % (a.seqs, a.seed) + text)
        print("wrote", a.doc)


if __name__ == "__main__":
    main()
