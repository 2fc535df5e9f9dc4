"""The claims and the report of tools/reproduce.py: each claim of the paper judged on the run's numbers (results.json),
and docs/reproduction.md written from them. reproduce.py --report-only recomputes both from results.json."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sensitivity  # noqa: E402  (tools/sensitivity.py, beside this file)
import real_study  # noqa: E402  (tools/real_study.py: the study on the real KITTI sequences)
from option_rows import one, select  # noqa: E402  (rows chosen by their option columns)
from paper_numbers import INITS, PAPER  # noqa: E402  (the paper's numbers, one table)

# The option table's defaults (noisevo options --json), set by reproduce.py's main: rows are selected by option
# columns.
DEFAULTS = {}
HERE = os.path.dirname(os.path.abspath(__file__))


def err(R, seq, init, refine, w):
    return R["vo"]["%s|%s|%s|%s" % (seq, init, refine, w)]


def bars(R, fig):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    for seq, w in (("kitti", "viso2"), ("kitti_stress", "viso2"), ("tsukuba", "none")):
        names = [n for n, _ in INITS]
        f, ax = plt.subplots(1, 2, figsize=(11, 4))
        ax[0].bar(names, [err(R, seq, n, "none", w)["t_err_percent"] for n in names])
        ax[1].bar(names, [1e3 * err(R, seq, n, "none", w)["r_err_deg_per_m"] for n in names], color="tab:orange")
        ax[0].set_ylabel("translation error (%)")
        ax[1].set_ylabel("rotation error (1e-3 deg/m)")
        for x in ax:
            x.tick_params(axis="x", rotation=45)
            x.set_title("initialisation, %s" % {"kitti": "KITTI-like (calibrated)", "kitti_stress": "KITTI-like stress test",
                                                 "tsukuba": "Tsukuba-like"}[seq], fontsize=9)
        f.tight_layout()
        f.savefig(os.path.join(fig, "init_%s.png" % seq), dpi=120)
        plt.close(f)


def improvement(motion, ref):
    return 100.0 * (motion / ref - 1.0) if ref > 0 else float("nan")


def claims(R):
    """The paper's claims, judged on the calibrated KITTI-like scene (and on the stress test where the claim needs a
    large bias); `must_hold` only where the verdict must come out so on exact synthetic data (reproduce_quick_test);
    `sensitivity` the verdict of section 8 for the claims that do not reproduce."""
    c = []
    S = R.get("sensitivity", {}).get("verdicts", {})
    def add(claim, holds, must_hold, detail, sens=""):
        c.append({"claim": claim, "holds": bool(holds), "must_hold": must_hold, "detail": detail, "sensitivity": sens})
    b = R["border_ratio"]
    add("border errors grow only with calibration bias (stress-test bias)",
        b["kitti_stress"] > 1.5 and b["kitti_unbiased"] < 1.2 and b["tsukuba"] < 1.2, True,
        "border/centre ratio: stress-biased KITTI-like %.2f, unbiased %.2f, Tsukuba-like %.2f" % (
            b["kitti_stress"], b["kitti_unbiased"], b["tsukuba"]))
    # The real frames' own ratio, from section 9 of the same run when it ran (docs/real-sequences.md otherwise).
    real06 = R.get("real", {}).get("06", {})
    real_ratio = ("%.2f" % real06["border_truth"]["median"][0]) if isinstance(real06, dict) and "border_truth" in real06 \
        else "docs/real-sequences.md"
    add("border errors grow with a calibration bias of realistic size", b["kitti"] > 1.5, False,
        ("border/centre ratio on the calibrated KITTI-like scene: %.2f (the real 06 frames: " + real_ratio + "). Its lens and "
        "rectification errors of realistic size (0.3 px of residual distortion at the corners, the measured roll and "
        "pitch) are below the noise; the border disparity error the real frames' rows measure (1.38 px at the edges, docs/real-sequences.md#the-physical-calibration) "
        "and their noise's growth toward the corners are what make it (docs/real-sequences.md#the-twin)") % b["kitti"])
    wb = [err(R, "kitti_stress", "msac", r, "viso2")["t_err_percent"] / err(R, "kitti_stress", "msac", r, "none")["t_err_percent"]
          for r in ("motion", "ba")]
    wu = [err(R, s, "msac", r, "viso2")["t_err_percent"] / err(R, s, "msac", r, "none")["t_err_percent"]
          for s in ("kitti_unbiased", "tsukuba") for r in ("motion", "ba")]
    add("the LIBVISO2 weighting helps only with calibration bias (stress-test bias)", max(wb) < 0.9 and min(wu) > 0.95,
        True, "t_err with / without weights: stress-biased %s, unbiased %s" % (
            ["%.2f" % x for x in wb], ["%.2f" % x for x in wu]))
    wc = [err(R, "kitti", "msac", r, "viso2")["t_err_percent"] / err(R, "kitti", "msac", r, "none")["t_err_percent"]
          for r in ("motion", "ba")]
    add("the LIBVISO2 weighting helps on KITTI (calibrated scene)", max(wc) < 0.95, False,
        "t_err with / without weights, MSAC + motion, + BA: %s. The weights down-weight the border rows, whose "
        "disparity error the real frames' twin measured" % ["%.2f" % x for x in wc])
    # The paper's gains on Tsukuba are 1-3%: judged on the mean improvement over the initialisers, per initialiser too
    # noisy a test.
    names = [n for n, _ in INITS if n != "erode"]
    gain_t = [improvement(err(R, "tsukuba", n, "motion", "none")["t_err_percent"], err(R, "tsukuba", n, "ba", "none")["t_err_percent"])
              for n in names]
    # A 1-3% effect: the quick run's 40 frames cannot resolve it (on the static scene it measured -3.6%), so only
    # the full run's verdict must hold.
    add("BA beats motion-only (Tsukuba-like, exact calibration; mean over the initialisers)", sum(gain_t) / len(gain_t) > 0,
        not R["quick"], "improvement 100(A_motion/A_BA - 1) in t_err: mean %.1f%%, per initialiser %s" % (
            sum(gain_t) / len(gain_t), ["%.1f" % g for g in gain_t]))
    gain = {s: [improvement(err(R, s, n, "motion", "viso2")["t_err_percent"], err(R, s, n, "ba", "viso2")["t_err_percent"])
                for n in names] for s in ("kitti", "kitti_stress")}
    mean = {s: sum(v) / len(v) for s, v in gain.items()}
    add("BA considerably improves on motion-only (KITTI-like; the paper: +96% to +130%)", mean["kitti"] > 50, False,
        "mean improvement in t_err over the initialisers: calibrated %.1f%% (per initialiser %s); stress test %.1f%%" % (
            mean["kitti"], ["%.1f" % g for g in gain["kitti"]], mean["kitti_stress"]), S.get("ba", ""))
    ek = err(R, "kitti", "erode", "none", "viso2")["t_err_percent"] / err(R, "kitti", "msac", "none", "viso2")["t_err_percent"]
    et = err(R, "tsukuba", "erode", "none", "none")["t_err_percent"] / err(R, "tsukuba", "msac", "none", "none")["t_err_percent"]
    add("ERODE fails at large motion and not at small", ek > 1.5 and ek > et, False,
        "t_err ERODE / MSAC: KITTI-like %.2f, Tsukuba-like %.2f" % (ek, et), S.get("erode", ""))
    rows = select(R["sweeps"]["noise_level"], DEFAULTS, init="acransac", refine="motion", classification="paper")
    th = [float(r["threshold_mean"]) for r in sorted(rows, key=lambda r: float(r["noise.sigma_px"]))]
    add("AC-RANSAC's threshold follows sigma", len(th) >= 2 and all(x < y for x, y in zip(th, th[1:])), True,
        "mean threshold per sigma: %s px" % ["%.2f" % x for x in th])
    rank = lambda s: sorted((err(R, s, n, "none", "viso2")["t_err_percent"], n) for n, _ in INITS)
    add("MSAC and AC-RANSAC are the best initialisers (KITTI-like)", rank("kitti")[0][1] in ("msac", "acransac"), False,
        "by t_err, calibrated: %s; stress test: %s" % (
            ", ".join("%s %.2f%%" % (n, t) for t, n in rank("kitti")[:3]),
            ", ".join("%s %.2f%%" % (n, t) for t, n in rank("kitti_stress")[:3])), S.get("init", ""))
    best = min((e["t_err_percent"], k) for k, e in R["vo"].items() if k.startswith("kitti|") and "|none|" not in k)
    ac_noise = err(R, "kitti", "acransac", "ba_noise", "viso2")["t_err_percent"]
    ac_ba = err(R, "kitti", "acransac", "ba", "viso2")["t_err_percent"]
    add("BA + inlier noise improves on BA (KITTI-like)", ac_noise < ac_ba, False,
        "AC-RANSAC t_err on the calibrated scene: BA %.3f%%, BA + noise %.3f%%; best refined run %s %.3f%%" % (
            ac_ba, ac_noise, best[1], best[0]))
    v2 = err(R, "kitti", "viso2", "none", "viso2")["t_err_percent"]
    add("our refinements outperform LIBVISO2", best[0] < v2, False,
        "calibrated KITTI-like: best %.3f%% vs LIBVISO2 %.3f%%" % (best[0], v2))
    return c


def write_report(R, path, out):
    rel = lambda p: os.path.relpath(p, os.path.dirname(os.path.abspath(path)))
    fig = os.path.join(out, "figures")
    L = []
    L.append("# Reproducing the paper synthetically\n")
    L.append("Written by `%s` on %s (%s; %d CPUs), %s, seed %d, in %.0f s. Every number below comes from that run "
             "(all of them in `%s`); rerunning the command with the same seed gives the same numbers (timings aside).\n" % (
                 R["command"], R["started_utc"], R["machine"]["host"], R["machine"]["cpus"], R["version"], R["seed"],
                 R["wall_seconds"], rel(os.path.join(out, "results.json"))))
    L.append("Synthetic scenes are not KITTI, but the KITTI-like one is calibrated on it. **KITTI-like** "
             "(`scenarios/kitti_calibrated.yaml`, %d frames, 1 m/frame), recalibrated on the real KITTI 06 frames by their "
             "twin (`noisevo twin`, docs/real-sequences.md#the-twin): their inlier noise (a Gaussian mixture, s = 0.10 px "
             "at the centre, 10%% of the measurements at 6×, growing toward the corners with a radial gain of 3.3) and "
             "their border disparity error as the rows measure it (1.38 px at the left and right edges: the physical "
             "calibration, docs/real-sequences.md#the-physical-calibration) with the step scale the twin solves for "
             "under it (a baseline error of +3.0 mm), on top of a calibration bias of realistic size (the measured "
             "right-camera roll and pitch; bounds for yaw, residual distortion and focal; docs/real-data.md), and 30%% outliers (uniform, near misses, a vehicle driving with the camera). "
             "**KITTI-like stress test** (`kitti_stress`, the scene of the earlier reproductions): Laplace noise "
             "σ = 0.5 px, the same outliers, and the kitti_border_bias bias (k1 = −0.08 and a 0.02° yaw: 20-100× a "
             "realistic calibration); `kitti_unbiased` is it without bias. **Tsukuba-like**: %d frames of 1 cm/frame, "
             "Laplace 0.5 px, exact calibration, a static scene%s. Tsukuba-like segments are the paper's 5, 10, 50, 100, 150, ..., 400 cm: the "
             "simulated path is 4 m, so they span it from a few frames to all of it, as the paper's do on its 1800 frames. "
             "New Tsukuba's ground truth is in cm, so the paper's Tsukuba rotation errors are most likely deg/cm: ours "
             "are given in both. %s %s\n" % (
                 R["frames"]["kitti"], R["frames"]["tsukuba"],
                 " with a moving object (--tsukuba-moving-object)" if R.get("tsukuba_moving_object") else "",
                 "Consecutive pairs share feature tracks (mean length 5.2 frames, what A-KAZE tracks on real KITTI 07, "
                 "tests/reference/opencv_tracks.py): a frame's measurement is the curr of one pair and the prev of the next."
                 if R.get("tracks") else "Every pair is an independent draw (--no-tracks).",
                 "**Quick run**: short sequences, so the KITTI metric uses segments of 4, 8, 16 m and 5, 10, 20 cm, not "
                 "the paper's lengths; absolute numbers are not comparable with the paper's, the comparisons are."
                 if R["quick"] else "KITTI metric on the paper's lengths (100, 150, …, 800 m; 5 cm … 4 m)."))
    L.append("## Claims\n\nEach claim is judged on the calibrated KITTI-like scene unless it names the stress test. "
             "Those that do not reproduce have a sensitivity result (section 8): one factor at a time around the "
             "calibrated scene, the conditions under which the paper's effect appears.\n")
    L.append("| claim of the paper | on synthetic data | detail | sensitivity (section 8) |\n|---|---|---|---|")
    for c in R["claims"]:
        L.append("| %s | %s | %s | %s |" % (c["claim"], "reproduced" if c["holds"] else "not reproduced", c["detail"],
                                           c.get("sensitivity", "")))
    L.append("")
    b = R["border_ratio"]
    L.append("## 1. The border bias and the LIBVISO2 weighting\n")
    L.append("Reprojection error under the true motion (two-view point, nominal rig), mean in the outer 20%% of columns "
             "over the central 20%%: calibrated KITTI-like **%.2f** (a realistic bias), stress test **%.2f** (residual "
             "radial distortion k1 = −0.08 and a 0.02° yaw of the right camera; docs/simulator.md explains the search), "
             "unbiased %.2f, Tsukuba-like %.2f. The border effect needs the stress test's bias; at a realistic one it is "
             "below the noise.\n" % (b["kitti"], b["kitti_stress"], b["kitti_unbiased"], b["tsukuba"]))
    L.append("![border](%s) ![border stress](%s) ![border tsukuba](%s)\n" % (
        rel(os.path.join(fig, "border_kitti.png")), rel(os.path.join(fig, "border_kitti_stress.png")),
        rel(os.path.join(fig, "border_tsukuba.png"))))
    L.append("| sequence | refinement | t_err without weights (%) | with (%) | r_err without (deg/m) | with |\n|---|---|---|---|---|---|")
    for s in ("kitti", "kitti_stress", "kitti_unbiased", "tsukuba"):
        for r in ("motion", "ba"):
            a0, a1 = err(R, s, "msac", r, "none"), err(R, s, "msac", r, "viso2")
            L.append("| %s | MSAC + %s | %.3f | %.3f | %.2e | %.2e |" % (s, r, a0["t_err_percent"], a1["t_err_percent"],
                                                                     a0["r_err_deg_per_m"], a1["r_err_deg_per_m"]))
    L.append("\nThe benefit of the weights against the bias size (pair-level sweep over k1 on the calibrated scene, its "
             "other bias components kept; −0.00057 is its own, −0.08 the stress test's; MSAC):\n")
    L.append("| k1 | configuration | trans err (mm) |\n|---|---|---|")
    for r in R["sweeps"]["bias_size"]:
        L.append("| %s | %s | %.2f |" % (r["calibration_bias.k1"], r["config"], 1e3 * float(r["trans_err_m_mean"])))
    L.append("\n## 2. Initialisation (1000 iterations, the same minimal samples for every scorer)\n")
    L.append("| initialiser | KITTI-like t_err (%) | r_err (1e-3 deg/m) | stress test t_err (%) | r_err (1e-3 deg/m) | "
             "Tsukuba-like t_err (%) | r_err (1e-3 deg/m) | r_err (1e-3 deg/cm) | paper, KITTI |\n|---|---|---|---|---|---|---|---|---|")
    for n, _ in INITS:
        k, ks, t = err(R, "kitti", n, "none", "viso2"), err(R, "kitti_stress", n, "none", "viso2"), err(R, "tsukuba", n, "none", "none")
        p = PAPER["init_kitti"].get(n)
        L.append("| %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.4f | %s |" % (
            n, k["t_err_percent"], 1e3 * k["r_err_deg_per_m"], ks["t_err_percent"], 1e3 * ks["r_err_deg_per_m"],
            t["t_err_percent"], 1e3 * t["r_err_deg_per_m"], 10 * t["r_err_deg_per_m"],
            "%.2f%% / %.2f" % (p[0], 1e3 * p[1]) if p else ""))
    for s in ("kitti", "tsukuba"):
        th = [x for x in err(R, s, "acransac", "none", "viso2" if s == "kitti" else "none")["thresholds"] if x is not None]
        m = sum(th) / len(th)
        sd = (sum((x - m) ** 2 for x in th) / len(th)) ** 0.5
        L.append("\nAC-RANSAC adaptive threshold per frame, %s-like: mean **%.2f px**, sd %.2f px." % (s, m, sd))
    L.append("\n![init kitti](%s) ![init kitti stress](%s) ![init tsukuba](%s)\n" % (
        rel(os.path.join(fig, "init_kitti.png")), rel(os.path.join(fig, "init_kitti_stress.png")),
        rel(os.path.join(fig, "init_tsukuba.png"))))
    for name in sorted(os.listdir(fig)):
        if name.startswith("thresholds_"):
            L.append("![%s](%s)" % (name, rel(os.path.join(fig, name))))
    L.append("\nThe cost functions of the initialisers (the paper's figure): ![costs](%s)\n" % rel(os.path.join(fig, "cost_functions.png")))
    L.append("## 3. Refinement: improvement 100·(A_motion/A_ref − 1) in %\n")
    title = {"kitti": "KITTI-like, calibrated", "kitti_stress": "KITTI-like stress test", "tsukuba": "Tsukuba-like"}
    for s, w, key in (("kitti", "viso2", "improve_kitti"), ("kitti_stress", "viso2", "improve_kitti"),
                      ("tsukuba", "none", "improve_tsukuba")):
        L.append("%s (ours; the paper's in brackets):\n" % title[s])
        L.append("| initialiser | BA translation | BA rotation | BA + noise translation | BA + noise rotation |\n|---|---|---|---|---|")
        for n, _ in INITS:
            if s.startswith("kitti") and n == "erode":
                continue
            m, ba, bn = err(R, s, n, "motion", w), err(R, s, n, "ba", w), err(R, s, n, "ba_noise", w)
            p = PAPER[key].get(n.replace("(T=2.79)", "(T=2.79)"))
            vals = (improvement(m["t_err_percent"], ba["t_err_percent"]), improvement(m["r_err_deg_per_m"], ba["r_err_deg_per_m"]),
                    improvement(m["t_err_percent"], bn["t_err_percent"]), improvement(m["r_err_deg_per_m"], bn["r_err_deg_per_m"]))
            L.append("| %s | %s |" % (n, " | ".join("%.1f%s" % (v, " [%.2f]" % p[i] if p else "") for i, v in enumerate(vals))))
        L.append("")
    L.append("The best refinement of each scene beside the paper's (the lowest t_err over every initialiser and refinement):\n")
    for s, w, pk in (("kitti", "viso2", "best_refine_kitti"), ("kitti_stress", "viso2", "best_refine_kitti"),
                     ("tsukuba", "none", "best_refine_tsukuba")):
        best = min(((n, r) for n, _ in INITS for r in ("motion", "ba", "ba_noise")),
                   key=lambda x: err(R, s, x[0], x[1], w)["t_err_percent"])
        v = err(R, s, best[0], best[1], w)
        unit = ("%.2e deg/m = %.2e deg/cm" % (v["r_err_deg_per_m"], v["r_err_deg_per_m"] / 100)) if s == "tsukuba" else \
            "%.2e deg/m" % v["r_err_deg_per_m"]
        L.append("- %s: %s + %s, %.3f%% and %s (the paper's best: %.2f%% and %.2e%s)." % (
            title[s], best[0], best[1], v["t_err_percent"], unit, PAPER[pk][0], PAPER[pk][1],
            ", most likely deg/cm" if s == "tsukuba" else " deg/m"))
    L.append("")
    L.append("## 4. LIBVISO2 on the same data\n")
    for s, w, pk in (("kitti", "viso2", "viso2_kitti"), ("kitti_stress", "viso2", "viso2_kitti"),
                     ("tsukuba", "none", "viso2_tsukuba")):
        v = err(R, s, "viso2", "none", w)
        if s == "tsukuba":
            L.append("- %s: %.3f%% and %.2e deg/m = %.2e deg/cm (paper: %.2f%% and %.2e, most likely deg/cm)." % (
                title[s], v["t_err_percent"], v["r_err_deg_per_m"], v["r_err_deg_per_m"] / 100, *PAPER[pk]))
        else:
            L.append("- %s: %.3f%% and %.2e deg/m (paper: %.2f%% and %.2e deg/m)." % (
                title[s], v["t_err_percent"], v["r_err_deg_per_m"], *PAPER[pk]))
    L.append("\nTrajectories from above (ground truth, AC-RANSAC + BA, LIBVISO2; calibrated KITTI-like): ![trajectories](%s)" %
             rel(os.path.join(fig, "trajectories.png")))
    L.append("\n## 5. Timing (single-threaded, per pair, from the VO reports; docs/performance.md has the benchmarks)\n")
    L.append("| initialiser | ms per pair | ms per iteration |\n|---|---|---|")
    for n, _ in INITS:
        e = err(R, "kitti", n, "none", "viso2")
        L.append("| %s | %.2f | %.4f |" % (n, e["init_ms"], e["init_ms"] / (1 if n == "erode" else 1000)))
    L.append("\n| refinement (after MSAC) | ms per pair |\n|---|---|")
    for r in ("motion", "ba", "ba_noise"):
        L.append("| %s | %.2f |" % (r, err(R, "kitti", "msac", r, "viso2")["refine_ms"]))
    L.append("\n## 6. Beyond the paper: against the Cramér–Rao bound\n")
    L.append("Pair-level sweeps on kitti_unbiased, the stress test without its bias (efficiency = tr(CRLB)/tr(covariance), translation):\n")
    for name, key in (("noise_level", "noise.sigma_px"), ("outlier_rate", "outliers.rate")):
        L.append("| %s | configuration | trans err (mm) | efficiency | F1 |\n|---|---|---|---|---|" % key)
        for r in R["sweeps"][name]:
            L.append("| %s | %s | %.2f | %.3f | %.3f |" % (r[key], r["config"], 1e3 * float(r["trans_err_m_mean"]),
                                                      float(r["efficiency_trans"]), float(r["f1_mean"])))
        L.append("")
    L.append("Figures of the sweeps: `%s`." % rel(fig))
    if "beyond" in R:
        L.extend(beyond_report(R["beyond"]))
    if "sensitivity" in R:
        L.extend(sensitivity.report(R["sensitivity"], rel, fig))
    if "real" in R:
        L.append("\n## 9. The study on real KITTI sequences with ground truth (tools/real_study.py)\n")
        L.append("The front end's matches of the real KITTI Odometry sequences %s, every initialiser × "
                 "refinement without and with the LIBVISO2 weights, per-pair errors against the ground truth with "
                 "percentile-bootstrap 95%% CIs over pairs; the synthetic verdict beside each claim is this run's "
                 "(above). docs/real-sequences.md discusses them. Figures: `%s`, `%s`.\n" % (
                     ", ".join("%s (%d pairs)" % (k, v["pairs"]) for k, v in R["real"].items() if isinstance(v, dict)),
                     rel(os.path.join(fig, "real_border.png")), rel(os.path.join(fig, "real_configs.png"))))
        L.append(real_study.markdown(R["real"], synthetic_verdicts(R)))
    L.extend(window_report(R))
    open(path, "w").write("\n".join(L) + "\n")


def window_report(R):
    """Section 10: the sliding window (vo --refine window|window_noise, K = 5) against two-view and motion-only."""
    if "kitti|msac|window|viso2" not in R["vo"]:
        return []
    L = ["\n## 10. Beyond the paper: the sliding window over the feature tracks (K = 5)\n",
         "`vo --refine window` refines the last 5 frames and their tracks after each pair's two-view BA; `window_noise` "
         "after BA + inlier noise, fitting Σ over the window (docs/refinement.md). KITTI metric t_err (%) and r_err "
         "(deg/m); the ratio columns are window / its pair refinement (below 1: the window is better). The real "
         "sequences' paired comparison is section 9's `window / ba` table.\n"]
    for s, w, title in (("kitti", "viso2", "KITTI-like, calibrated (LIBVISO2 weights, as section 3)"),
                        ("kitti_unbiased", "none", "KITTI-like stress scene without calibration bias")):
        L.append("%s:\n" % title)
        L.append("| initialiser | motion | ba | window | ba_noise | window_noise | window / ba | window_noise / ba_noise |")
        L.append("|---|---|---|---|---|---|---|---|")
        for n, _ in INITS:
            keys = [(s, n, r, w) for r in ("motion", "ba", "window", "ba_noise", "window_noise")]
            if not all("%s|%s|%s|%s" % k in R["vo"] for k in keys):
                continue
            v = [err(R, *k) for k in keys]
            cell = lambda x: "%.3f%%, %.2e" % (x["t_err_percent"], x["r_err_deg_per_m"])
            L.append("| %s | %s | %.3f | %.3f |" % (n, " | ".join(cell(x) for x in v),
                                                   v[2]["t_err_percent"] / v[1]["t_err_percent"],
                                                   v[4]["t_err_percent"] / v[3]["t_err_percent"]))
        L.append("")
    return L


def synthetic_verdicts(R):
    """This run's synthetic claims, keyed as tools/real_study.py's rows."""
    keys = {"BA considerably improves on motion-only": "ba_vs_motion", "BA + inlier noise improves on BA": "ba_noise_vs_ba",
            "the LIBVISO2 weighting helps on KITTI (calibrated scene)": "weights",
            "MSAC and AC-RANSAC are the best initialisers": "initialisers", "ERODE fails at large motion": "erode",
            "border errors grow with a calibration bias of realistic size": "border"}
    out = {}
    for c in R.get("claims", []):
        for prefix, key in keys.items():
            if c["claim"].startswith(prefix):
                out[key] = "%s: %s" % ("reproduced" if c["holds"] else "not reproduced", c["detail"])
    return out


def beyond_verdicts(B):
    """The issue's 'what it must show', judged on the shipped sweeps: (claim, holds, detail)."""
    v = []
    row = lambda name, key, value, **options: one(B[name], DEFAULTS, {key: value}, **options)
    mm = lambda r, s="mean": 1e3 * float(r["trans_err_m_" + s])
    sig = sorted({float(r["noise.sigma_px"]) for r in B["beyond_noise"]})
    beats, within = [], []
    for s in sig:
        m, ms, ac = (row("beyond_noise", "noise.sigma_px", s, init=i) for i in ("magsacpp", "msac", "acransac"))
        if s >= 1:
            beats.append((s, mm(m), mm(ms, "ci95_lo")))
        within.append((s, mm(m), mm(ac, "ci95_hi")))
    v.append(("MAGSAC++ (untuned, sigma_max 8 px) beats MSAC's fixed T for sigma >= 1 px", all(a < b for _, a, b in beats),
              "; ".join("sigma %g: %.2f mm vs MSAC's CI from %.2f" % x for x in beats)))
    v.append(("MAGSAC++ is within AC-RANSAC's CIs or better", all(a <= b for _, a, b in within),
              "; ".join("sigma %g: %.2f mm vs AC-RANSAC's CI up to %.2f" % x for x in within)))
    e = one(B["beyond_efficiency"], DEFAULTS, lo=True)
    eb = one(B["beyond_efficiency"], DEFAULTS, lo=True, refine="ba")
    em = one(B["beyond_efficiency"], DEFAULTS)
    v.append(("LO-MSAC + motion reaches >= 0.9 CRLB efficiency on kitti_like", float(e["efficiency_trans"]) >= 0.9,
              "LO-MSAC + motion %.2f (MSAC + motion %.2f: the ceiling is motion-only's, which ignores the frame k-1 "
              "noise of the triangulated points); LO-MSAC + BA %.2f" % (
                  float(e["efficiency_trans"]), float(em["efficiency_trans"]), float(eb["efficiency_trans"]))))
    u = row("beyond_outliers", "outliers.rate", 0.5, adaptive=True)
    ps = row("beyond_outliers", "outliers.rate", 0.5, adaptive=True, sampling="prosac", sprt=True)
    p = row("beyond_outliers", "outliers.rate", 0.5, adaptive=True, sampling="prosac")
    speed = float(u["init_ms_mean"]) / float(ps["init_ms_mean"])
    equal = mm(ps, "ci95_lo") <= mm(u, "ci95_hi") and mm(u, "ci95_lo") <= mm(ps, "ci95_hi")
    v.append(("PROSAC + SPRT: >= 2x less time at 50% outliers, with equal error", speed >= 2 and equal,
              "initialisation %.3f ms vs %.3f ms (%.1fx; PROSAC alone %.1fx), %.0f vs %.0f samples; error %.2f vs %.2f mm" % (
                  float(ps["init_ms_mean"]), float(u["init_ms_mean"]), speed, float(u["init_ms_mean"]) / float(p["init_ms_mean"]),
                  float(ps["iterations_mean"]), float(u["iterations_mean"]), mm(ps), mm(u))))
    return v


def beyond_report(B):
    L = ["\n## 7. Beyond the paper: MAGSAC++, LO-RANSAC, PROSAC + SPRT, the exact stopping rule\n",
         "From the shipped sweeps `scenarios/sweeps/beyond_*.yaml` (docs/noise-models.md describes each method). "
         "Verdicts on what each was expected to show:\n"]
    for claim, holds, detail in beyond_verdicts(B):
        L.append("- **%s**: %s. %s" % (claim, "holds" if holds else "does not hold", detail))
    L.append("\nNoise level (30% outliers; translation error, mean and 95% CI, mm):\n")
    L.append("| sigma px | configuration | trans err (mm) | 95% CI | efficiency | F1 |\n|---|---|---|---|---|---|")
    for r in B["beyond_noise"]:
        L.append("| %s | %s | %.2f | %.2f–%.2f | %.2f | %.3f |" % (
            r["noise.sigma_px"], r["config"], 1e3 * float(r["trans_err_m_mean"]), 1e3 * float(r["trans_err_m_ci95_lo"]),
            1e3 * float(r["trans_err_m_ci95_hi"]), float(r["efficiency_trans"]), float(r["f1_mean"])))
    L.append("\nOutlier rate (sigma 0.5 px, adaptive at p = 0.999, at most 1000 samples, one thread):\n")
    L.append("| outliers | configuration | success | trans err (mm) | samples | init ms |\n|---|---|---|---|---|---|")
    for r in B["beyond_outliers"]:
        L.append("| %s | %s | %.2f | %.2f | %.0f | %.3f |" % (
            r["outliers.rate"], r["config"], float(r["success_rate"]), 1e3 * float(r["trans_err_m_mean"]),
            float(r["iterations_mean"]), float(r["init_ms_mean"])))
    L.append("\nStopping rule (50% outliers, MSAC, p = 0.999): samples drawn, standard against exact:\n")
    L.append("| rows | configuration | samples | trans err (mm) |\n|---|---|---|---|")
    for r in B["beyond_stopping"]:
        L.append("| %s | %s | %.1f | %.2f |" % (r["scene.points_per_pair"], r["config"], float(r["iterations_mean"]),
                                               1e3 * float(r["trans_err_m_mean"])))
    L.append("\nEfficiency on kitti_like (Gaussian 0.5 px, 30% outliers):\n")
    L.append("| configuration | trans err (mm) | efficiency |\n|---|---|---|")
    for r in B["beyond_efficiency"]:
        L.append("| %s | %.2f | %.2f |" % (r["config"], 1e3 * float(r["trans_err_m_mean"]), float(r["efficiency_trans"])))
    L.append("\nMAGSAC++ beside OpenCV's USAC_MAGSAC on the same rows, single thread: the benchmark `magsac/*` "
             "(docs/performance.md).")
    return L
