#!/usr/bin/python3
"""The simulated twin of a real KITTI sequence: does noise measured on the real frames predict the real error?

  twin_study.py --noisevo BIN --kitti ROOT --out DIR [--seqs 06,01] [--trials N] [--configs init/refine[+viso2],...]
                [--seed S] [--jobs N] [--doc FILE] [--quick]

The first, scripted twin, kept for its variants (the right camera's own k1, constant disparity offsets) and the stereo
rows' test of a right-camera k1; `noisevo twin` is the twin itself (docs/real-sequences.md#the-twin). For each sequence:
  geometry  the front end's real matches (`noisevo matches`), each row's point fitted to both frames under the
            ground-truth motion (tools/plot.py two_view_residuals), the real rows per pair, the ground-truth poses;
  noise     the rows' two-view residuals under MSAC + BA's motion (--noise-from truth: the ground truth's), times sqrt(2) (the fitted point absorbs
            half of a row's six degrees of freedom), standardised per coordinate by the robust sigma of their tenth
            of the image columns; a twin row's noise is its own tenth's sigma times a standardised residual drawn
            from the pooled empirical distribution (so the tails, and the border effect's growth of the spread, are
            the real ones; the correlation between coordinates and along tracks is not kept);
  outliers  rows whose two-view residual exceeds CUT (3 px) are the real outliers: kept verbatim, as measured;
  variants  `twin` (the above), `twin_flat` (one sigma for the whole image: no border effect), and `real` (the
            front end's matches themselves).
Every configuration runs on the real matches and on TRIALS twin draws of each variant through `noisevo vo --sequence`.
Writes DIR/comparison.csv (config, real_trans_err_mm, real_rot_err_deg, twin_trans_err_mm and its 95% CI over the
trials, twin_rot_err_deg, twin_flat_trans_err_mm, real_poses), DIR/twin_study.json and DIR/figures/twin_*.png.
"""
import argparse
import csv
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot  # noqa: E402
import real_study  # noqa: E402

CUT_PX = 3.0
DEFAULT_CONFIGS = ["msac/motion", "msac/ba", "msac/ba_noise", "acransac/ba", "msac/motion+viso2", "msac/ba+viso2"]


def parse_config(text):
    weights = "viso2" if text.endswith("+viso2") else "none"
    init, refine = text.replace("+viso2", "").split("/")
    return init, refine, weights


def noise_model(res, width, flat, noise_scale=1.0):
    """Per tenth of the columns (or one band when flat), per coordinate: the robust sigma of sqrt(2) x the inlier
    residuals; and the pooled standardised residuals to draw from."""
    r = res["residual"] * np.sqrt(2.0)
    inl = np.linalg.norm(res["residual"], axis=1) < CUT_PX
    band = np.zeros(len(r), int) if flat else np.clip((res["ul"] / width * 10).astype(int), 0, 9)
    sigma = np.ones((10, 6))
    for b in range(10):
        m = inl & (band == b)
        if m.sum() >= 20:
            sigma[b] = 1.4826 * np.median(np.abs(r[m] - np.median(r[m], axis=0)), axis=0)
        elif flat:
            break
    if flat:
        sigma[:] = sigma[0]
    std = r[inl] / sigma[band[inl]]
    sigma = sigma * noise_scale  # 0: a noiseless twin (the exact projections; the outliers as measured)
    return sigma, std, inl, band


def write_twin(folder, dst, res, gt, model, rng, terms=None):
    """One twin draw of the real matches folder FOLDER into DST, with the calibration terms of TERMS (a dict; each
    absent term is zero, the scale one): d, the disparity offset (px), is added to every twin
    row's uR in both frames: a right-camera principal point that the nominal calibration misses (the disparity
    measured that much too small). b (px) adds b ((u - cx)/cx)^2 to uR instead: a disparity
    error that grows toward the borders, as a right-camera radial distortion the rectification misses does. s
    multiplies the motion's translation the twin is drawn from (the ground truth's own scale error: the twin is
    still judged against the unscaled ground truth). k distorts the twin's right image alone, radially about the
    principal point: uR = cx + f x_r (1 + k r_r^2), the simulator's calibration_bias.right.k1."""
    terms = terms or {}
    disparity_offset, border_offset = terms.get("d", 0.0), terms.get("b", 0.0)
    scale, right_k1 = terms.get("s", 1.0), terms.get("k", 0.0)
    f, cx, cy, B = plot.read_calib(os.path.join(folder, "calib.txt"))
    sigma, std, inl, band = model
    os.makedirs(os.path.join(dst, "matches"), exist_ok=True)
    for name in ("calib.txt", "poses.txt"):
        with open(os.path.join(folder, name)) as a, open(os.path.join(dst, name), "w") as b:
            b.write(a.read())
    for k in range(1, len(gt)):
        path = os.path.join(folder, "matches", "%06d.csv" % k)
        rows = plot.read_csv(path)
        header = list(rows[0].keys()) if rows else ["id", "ul_prev", "ur_prev", "v_prev", "ul", "ur", "v"]
        m = res["pair"] == k
        idx = np.flatnonzero(m)
        X = np.linalg.inv(gt[k]) @ gt[k - 1]
        X[:3, 3] *= scale
        Y = res["point"][idx]
        z0 = plot.project(f, cx, cy, B, Y)
        z1 = plot.project(f, cx, cy, B, Y @ X[:3, :3].T + X[:3, 3])
        draw = std[rng.integers(0, len(std), size=len(idx))] * sigma[band[idx]]
        sim = np.concatenate([z0, z1], 1) + draw
        if right_k1:
            for col in (1, 4):
                xr, yr = (sim[:, col] - cx) / f, (sim[:, col + 1] - cy) / f  # the row of the same frame
                sim[:, col] = cx + f * xr * (1 + right_k1 * (xr * xr + yr * yr))
        sim[:, 1] += disparity_offset + border_offset * ((sim[:, 0] - cx) / cx) ** 2
        sim[:, 4] += disparity_offset + border_offset * ((sim[:, 3] - cx) / cx) ** 2
        by_row = {int(res["row"][i]): j for j, i in enumerate(idx)}
        with open(os.path.join(dst, "matches", "%06d.csv" % k), "w", newline="") as out:
            w = csv.DictWriter(out, header)
            w.writeheader()
            for i, row in enumerate(rows):
                j = by_row.get(i)
                if j is not None and inl[idx[j]]:
                    row = dict(row)
                    for c, v in zip(("ul_prev", "ur_prev", "v_prev", "ul", "ur", "v"), sim[j]):
                        row[c] = "%.4f" % v
                w.writerow(row)  # an outlier (or a row without a point) is the real one, verbatim


def study(noisevo, root, out, seqs, trials, configs, seed, jobs, quick, noise_from="estimate", offsets=(),
          border_offsets=(), combined=(), fit=False, noise_scale=1.0):
    runner = real_study.Runner(noisevo, out, seed, jobs)
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    R = {"seed": seed, "trials": trials, "cut_px": CUT_PX, "configs": configs, "noise_from": noise_from}
    for seq in seqs:
        folder = os.path.join(out, "matches_%s" % seq)
        cmd = [noisevo, "matches", "--kitti", root, "--seq", seq, "--out", folder]
        if quick:
            cmd += ["--last", "10"]
        real_study.run(cmd)
        gt = plot.read_poses(os.path.join(folder, "poses.txt"))
        f, cx, cy, B = plot.read_calib(os.path.join(folder, "calib.txt"))
        res = plot.two_view_residuals(folder, poses=gt, inliers_only=False)
        # The noise: the residuals under the ground-truth motion hold the ground truth's own error too (06's
        # interpolated rotation over pairs 1-11 puts a median 1.2 px on every row there); under MSAC + BA's motion
        # they are the measurements' spread about the motion that fits them best.
        noise_res = res
        if noise_from == "estimate":
            est, _ = runner.vo(folder, "msac", "ba", "none", "noise_%s" % seq)
            noise_res = plot.two_view_residuals(folder, poses=plot.read_poses(est), inliers_only=False)
            if len(noise_res["pair"]) != len(res["pair"]) or np.any(noise_res["row"] != res["row"]):
                sys.exit("twin_study: the rows with a point differ between the two motions")
        models = {"twin": noise_model(noise_res, 2 * cx, False, noise_scale),
                  "twin_flat": noise_model(noise_res, 2 * cx, True, noise_scale)}
        S = {"rows": int(len(res["pair"])), "outlier_rate": float(1 - models["twin"][2].mean()),
             "sigma_by_tenth_px": models["twin"][0].tolist(), "sigma_flat_px": models["twin_flat"][0][0].tolist()}
        if fit:
            S["calibration_fit"] = fit_calibration(runner, folder, res, gt, models["twin"], seq, seed, out)
            S["calibration_fit_right_k1"] = fit_calibration(runner, folder, res, gt, models["twin"], seq, seed, out,
                                                            term="k")
            c = S["calibration_fit"]["chosen"]
            k = S["calibration_fit_right_k1"]["chosen"]
            combined = list(combined) + [{"b": c["b"], "s": c["s"], "fit": 1.0}, {"k": k["k"], "s": k["s"], "fit": 2.0}]
            S["rows_test_of_right_k1"] = rows_test_of_right_k1(noisevo, root, seq, out)
        folders = {"real": [folder]}
        # (name, noise model, calibration terms) of every twin drawn.
        variants = [(name, model, {}) for name, model in models.items()]
        variants += [("twin_d%g" % d, models["twin"], {"d": d}) for d in offsets]
        variants += [("twin_db%g" % b, models["twin"], {"b": b}) for b in border_offsets]
        for c in combined:
            terms = {k: v for k, v in c.items() if k != "fit"}
            name = ({1.0: "twin_cal", 2.0: "twin_calk"}[c["fit"]] if c.get("fit")
                    else "twin_c%s" % "_".join("%s%g" % kv for kv in sorted(terms.items())))
            variants.append((name, models["twin"], terms))
        for name, model, terms in variants:
            folders[name] = []
            for t in range(trials):
                dst = os.path.join(out, "%s_%s_%02d" % (name, seq, t))
                write_twin(folder, dst, res, gt, model, np.random.default_rng([seed, int(seq), t, len(name)]), terms)
                folders[name].append(dst)
        jobs_list = [(fo, *parse_config(c), "%s_%s" % (os.path.basename(fo), c.replace("/", "-").replace("+", "_")))
                     for c in configs for fos in folders.values() for fo in fos]
        results = runner.many(jobs_list)
        per = {}
        for (fo, i, r, w, tag), (est, rep) in zip(jobs_list, results):
            t, rot, step = real_study.pair_errors(gt, plot.read_poses(est))
            c = "%s/%s%s" % (i, r, "+viso2" if w == "viso2" else "")
            kind = "real" if fo == folder else os.path.basename(fo).rsplit("_", 2)[0]
            per.setdefault(c, {}).setdefault(kind, []).append((t.mean(), rot.mean(), est, step.mean()))
        S["configs"] = {}
        for c, kinds in per.items():
            row = {"real_trans_err_mm": kinds["real"][0][0], "real_rot_err_deg": kinds["real"][0][1],
                   "real_step_ratio": kinds["real"][0][3], "real_poses": os.path.relpath(kinds["real"][0][2], out)}
            for kind in [k for k in kinds if k != "real"]:
                m = np.array([x[0] for x in kinds[kind]])
                rr = np.array([x[1] for x in kinds[kind]])
                half = 1.96 * m.std(ddof=1) / np.sqrt(len(m)) if len(m) > 1 else float("nan")
                row[kind + "_trans_err_mm"] = float(m.mean())
                row[kind + "_trans_err_mm_ci95"] = float(half)
                row[kind + "_rot_err_deg"] = float(rr.mean())
                row[kind + "_step_ratio"] = float(np.mean([x[3] for x in kinds[kind]]))
            row["twin_over_real"] = row["twin_trans_err_mm"] / row["real_trans_err_mm"]
            S["configs"][c] = row
        R[seq] = S
    with open(os.path.join(out, "comparison.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["sequence", "config", "real_trans_err_mm", "real_rot_err_deg", "twin_trans_err_mm",
                    "twin_trans_err_mm_ci95", "twin_rot_err_deg", "twin_flat_trans_err_mm", "twin_over_real",
                    "real_poses"])
        for seq in seqs:
            for c, row in R[seq]["configs"].items():
                w.writerow([seq, c, "%.3f" % row["real_trans_err_mm"], "%.5f" % row["real_rot_err_deg"],
                            "%.3f" % row["twin_trans_err_mm"], "%.3f" % row["twin_trans_err_mm_ci95"],
                            "%.5f" % row["twin_rot_err_deg"], "%.3f" % row["twin_flat_trans_err_mm"],
                            "%.3f" % row["twin_over_real"], row["real_poses"]])
    with open(os.path.join(out, "twin_study.json"), "w") as f:
        json.dump(R, f, indent=1)
    figure(R, seqs, out)
    return R


FIT_BORDER_PX = (0.0, 0.35, 0.7, 1.0, 1.5, 2.0, 3.0)
FIT_RIGHT_K1 = (0.0, 0.0025, 0.005, 0.0075, 0.01, 0.015, 0.02)
FIT_SCALE = (1.0, 1.02, 1.04, 1.06)


def fit_calibration(runner, folder, res, gt, model, seq, seed, out, trials=2, term="b"):
    """The twin's calibration fitted on the real frames: a border disparity term (term "b": b ((u - cx)/cx)^2 px,
    the same sign at both borders) or the right camera's own radial k1 (term "k": odd about the principal point),
    and the scale s, whose twin gives MSAC + BA's mean step ratio |t_est|/|t_gt|, without and with the LIBVISO2
    weights, closest to the real ones (least squares on their logs over a grid). Only the step ratios are fitted;
    the errors the twin then predicts are not."""
    real = {}
    for w in ("none", "viso2"):
        est, _ = runner.vo(folder, "msac", "ba", w, "fitreal_%s" % seq)
        real[w] = float(real_study.pair_errors(gt, plot.read_poses(est))[2].mean())
    jobs, keys = [], []
    for value in (FIT_BORDER_PX if term == "b" else FIT_RIGHT_K1):
        for s in FIT_SCALE:
            for t in range(trials):
                dst = os.path.join(out, "fit_%s_%s%g_s%g_%d" % (seq, term, value, s, t))
                write_twin(folder, dst, res, gt, model, np.random.default_rng([seed, int(seq), t, 99]),
                           {term: value, "s": s})
                for w in ("none", "viso2"):
                    jobs.append((dst, "msac", "ba", w, os.path.basename(dst)))
                    keys.append((value, s, w))
    ratios = {}
    for (value, s, w), (est, _) in zip(keys, runner.many(jobs)):
        ratios.setdefault((value, s), {}).setdefault(w, []).append(
            float(real_study.pair_errors(gt, plot.read_poses(est))[2].mean()))
    grid = []
    for (value, s), r in ratios.items():
        loss = sum((np.log(np.mean(r[w])) - np.log(real[w])) ** 2 for w in ("none", "viso2"))
        grid.append({term: value, "s": s, "step_none": float(np.mean(r["none"])), "step_viso2": float(np.mean(r["viso2"])),
                     "loss": float(loss)})
    best = min(grid, key=lambda g: g["loss"])
    return {"real_step_none": real["none"], "real_step_viso2": real["viso2"], "grid": grid,
            "chosen": {term: best[term], "s": best["s"]}}


def rows_test_of_right_k1(noisevo, root, seq, out, frames=(0, 10, 20, 30, 40, 50)):
    """The stereo rows' own test of a right-camera radial k1: a right-only k1 moves vR by f y k1 r_r^2 (odd in y),
    which vL - vR shows and the disparity-only border term does not. vL - vR of the A-KAZE stereo matches of a few
    frames (noisevo stereo-stats), fitted by least squares to an offset, a roll-like x term, a y-scale term and the
    right-k1 term; returns k1 and its standard error."""
    cal = plot.read_calib(os.path.join(out, "matches_%s" % seq, "calib.txt"))
    f, cx, cy = cal[0], cal[1], cal[2]
    u_r, v, dv = [], [], []
    images = os.path.join(root, "sequences", seq)
    for k in frames:
        left = os.path.join(images, "image_0", "%06d.png" % k)
        if not os.path.exists(left):
            continue
        csv_path = os.path.join(out, "stereo_%s_%06d.csv" % (seq, k))
        real_study.run([noisevo, "stereo-stats", "--left", left, "--right",
                        os.path.join(images, "image_1", "%06d.png" % k), "--csv", csv_path])
        for r in plot.read_csv(csv_path):
            u_r.append(float(r["ur"])), v.append(float(r["vl"])), dv.append(float(r["dv"]))
    u_r, v, dv = np.array(u_r), np.array(v), np.array(dv)
    ok = np.abs(dv - np.median(dv)) < 1.5
    xr, y = (u_r - cx) / f, (v - cy) / f
    A = np.stack([np.ones_like(xr), xr, y, -f * y * (xr * xr + y * y)], 1)[ok]
    c = np.linalg.lstsq(A, dv[ok], rcond=None)[0]
    r = dv[ok] - A @ c
    se = np.sqrt(np.linalg.inv(A.T @ A)[3, 3] * np.var(r))
    return {"right_k1": float(c[3]), "right_k1_se": float(se), "matches": int(ok.sum()), "frames": len(frames)}


def figure(R, seqs, out):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, len(seqs), figsize=(5.5 * len(seqs), 4.5), squeeze=False)
    for a, seq in zip(ax[0], seqs):
        C = R[seq]["configs"]
        names = list(C)
        x = np.arange(len(names))
        kinds = [("real", "real"), ("twin", "twin: measured noise by column"), ("twin_flat", "twin: one sigma")]
        if "twin_cal_trans_err_mm" in C[names[0]]:
            kinds.append(("twin_cal", "twin + fitted border disparity error and scale"))
        if "twin_calk_trans_err_mm" in C[names[0]]:
            kinds.append(("twin_calk", "twin + fitted right-camera k1 and scale"))
        width = 0.8 / len(kinds)
        for j, (kind, label) in enumerate(kinds):
            key = "real_trans_err_mm" if kind == "real" else kind + "_trans_err_mm"
            err = None if kind == "real" else [C[n][kind + "_trans_err_mm_ci95"] for n in names]
            a.bar(x + (j - (len(kinds) - 1) / 2) * width, [C[n][key] for n in names], width, yerr=err, label=label)
        a.set_xticks(x)
        a.set_xticklabels(names, rotation=30, ha="right", fontsize=7)
        a.set_ylabel("mean per-pair translation error (mm)")
        a.set_title("KITTI %s: real against its twin" % seq, fontsize=9)
        a.set_ylim(0, 1.45 * max(max(C[n]["real_trans_err_mm"] for n in names),
                                 max(C[n].get("twin_cal_trans_err_mm", 0) for n in names)))
        a.legend(fontsize=7, loc="upper right")
        a.grid(alpha=0.3, axis="y")
    plot.save(fig, os.path.join(out, "figures"), "twin_real_vs_twin.png")


def parse_variants(text, ap):
    out = []
    for spec in [s for s in text.split(";") if s.strip()]:
        c = {}
        for kv in spec.split(","):
            k, _, v = kv.partition("=")
            k = k.strip()
            if k not in ("d", "b", "s", "k") or k in c:
                ap.error("--variants: '%s': each term is d=, b=, s= or k=, once" % spec)
            try:
                c[k] = float(v)
            except ValueError:
                ap.error("--variants: '%s': '%s' is not a number" % (spec, v))
            if not np.isfinite(c[k]) or (k == "s" and not 0.5 < c[k] < 2) or (k in "db" and abs(c[k]) > 20) or (
                    k == "k" and abs(c[k]) > 0.5):
                ap.error("--variants: '%s': %s out of range (d, b within 20 px; s in (0.5, 2); k within 0.5)" % (spec, k))
        out.append(c)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--noisevo", required=True)
    ap.add_argument("--kitti", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seqs", default="06,01")
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--configs", default=",".join(DEFAULT_CONFIGS))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--quick", action="store_true", help="frames 0-10 only")
    ap.add_argument("--noise-from", choices=["estimate", "truth"], default="estimate",
                    help="the residuals the noise is measured on: under MSAC + BA's motion (default) or the ground "
                         "truth's (which holds the ground truth's own error too)")
    ap.add_argument("--disparity-offsets", default="", help="px, comma-separated: twins whose uR is shifted by each "
                    "(a right-camera principal point error), beside the others")
    ap.add_argument("--border-offsets", default="", help="px, comma-separated: twins whose uR is shifted by each "
                    "times ((u - cx)/cx)^2 (a disparity error growing toward the borders)")
    ap.add_argument("--noise-scale", type=float, default=1.0,
                    help="multiplies the twin's measured noise (0: noiseless, the test of the twin's geometry)")
    ap.add_argument("--fit-calibration", action="store_true",
                    help="fit the twin's border disparity term and scale to the real step ratios (a grid; then the "
                         "twin_cal variant predicts every configuration)")
    ap.add_argument("--variants", default="", help="twins with several terms at once, ';'-separated, each "
                    "comma-separated key=value with d (disparity offset, px), b (border offset, px), s (scale of "
                    "the true translation), k (the right camera's own radial k1), e.g. 'b=0.7;b=0.7,s=1.04;k=0.01'")
    a = ap.parse_args()
    if a.trials < 2:
        ap.error("--trials must be at least 2 (the twin's CI)")
    if a.jobs < 1:
        ap.error("--jobs must be at least 1")
    if not (0 <= a.noise_scale <= 10):
        ap.error("--noise-scale must be in [0, 10]")
    configs = [c for c in a.configs.split(",") if c]
    for c in configs:
        try:
            parse_config(c)
        except ValueError:
            ap.error("--configs: '%s' is not init/refine[+viso2]" % c)
    R = study(a.noisevo, a.kitti, a.out, [s for s in a.seqs.split(",") if s], a.trials, configs, a.seed, a.jobs,
              a.quick, a.noise_from, [float(x) for x in a.disparity_offsets.split(",") if x],
              [float(x) for x in a.border_offsets.split(",") if x], parse_variants(a.variants, ap), a.fit_calibration,
              a.noise_scale)
    for seq in [s for s in a.seqs.split(",") if s]:
        print("KITTI %s: %d rows, %.1f%% beyond %g px" % (seq, R[seq]["rows"], 100 * R[seq]["outlier_rate"], CUT_PX))
        if "calibration_fit" in R[seq]:
            f = R[seq]["calibration_fit"]
            g = R[seq]["calibration_fit_right_k1"]
            print("  calibration fitted on the step ratios (real %.4f, %.4f with the weights): b = %g px, s = %g; "
                  "or right k1 = %g, s = %g" % (f["real_step_none"], f["real_step_viso2"], f["chosen"]["b"],
                                                f["chosen"]["s"], g["chosen"]["k"], g["chosen"]["s"]))
            t = R[seq]["rows_test_of_right_k1"]
            print("  the stereo rows (vL - vR, %d matches) measure a right-camera k1 of %.4f +- %.4f" % (
                t["matches"], t["right_k1"], t["right_k1_se"]))
        for c, row in R[seq]["configs"].items():
            print("  %-20s real %7.2f mm (step %.4f)  twin %7.2f +- %5.2f mm (%.2fx)  one-sigma twin %7.2f mm%s" % (
                c, row["real_trans_err_mm"], row["real_step_ratio"], row["twin_trans_err_mm"],
                row["twin_trans_err_mm_ci95"], row["twin_over_real"], row["twin_flat_trans_err_mm"],
                "".join("  %s %.2f mm (step %.4f)" % (k[:-len("_trans_err_mm")], row[k],
                                                     row[k[:-len("_trans_err_mm")] + "_step_ratio"])
                        for k in row if k.startswith(("twin_d", "twin_c")) and k.endswith("_trans_err_mm"))))
            if "twin_cal_trans_err_mm" in row:
                print("  %-20s calibrated twin %.2f mm = %.2fx the real error (right-k1 twin %.2f mm = %.2fx)" % (
                    c, row["twin_cal_trans_err_mm"], row["twin_cal_trans_err_mm"] / row["real_trans_err_mm"],
                    row["twin_calk_trans_err_mm"], row["twin_calk_trans_err_mm"] / row["real_trans_err_mm"]))


if __name__ == "__main__":
    main()
