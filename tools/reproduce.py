#!/usr/bin/python3
"""Reproduce the paper's study synthetically, with exact truth: one command, one report.

  reproduce.py --noisevo BIN --out DIR [--quick] [--seed S] [--report FILE] [--jobs N]

Runs, through the noisevo binary, the experiments of docs/reproduction.md: (1) the border bias and the LIBVISO2
weighting, (2) the initialisers with the KITTI metric and the AC-RANSAC threshold per frame, (3) the refinement
strategies and the paper's improvement figure, (4) the LIBVISO2 baseline, (5) timing, (6) beyond the paper: noise-level
and outlier sweeps against the Cramer-Rao bound, (7) MAGSAC++, LO-RANSAC, PROSAC + SPRT, (8) the sensitivity study of
each claim that does not reproduce (tools/sensitivity.py), (9) the same study on the real KITTI sequences 06 and 01
with ground truth, when ../shared/data has them (tools/real_study.py), (10) the sliding window over the feature tracks
against two-view BA and motion-only refinement (its real-data half is in section 9's window tables). The KITTI-like scene is the calibrated one
(scenarios/kitti_calibrated.yaml: measured noise, realistic calibration bias, feature tracks); the earlier KITTI-like
scene (Laplace 0.5 px, the kitti_border_bias stress bias) is run beside it as a stress test. Writes DIR/results.json (every number), DIR/figures/*.png, and the
report (default DIR/reproduction.md). --quick: short sequences and few trials, a few minutes on 2 cores.
"""
import argparse
import concurrent.futures
import csv
import datetime
import json
import os
import platform
import re
import shutil
import subprocess
import sys

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sensitivity  # noqa: E402  (tools/sensitivity.py, beside this file)
import real_study  # noqa: E402  (tools/real_study.py: the study on the real KITTI sequences)
from option_rows import option_defaults  # noqa: E402
from paper_numbers import INITS, add_study_arguments  # noqa: E402  (the paper's numbers and initialisers)
from reproduce_report import DEFAULTS, bars, claims, write_report  # noqa: E402  (the claims and the report)

HERE = os.path.dirname(os.path.abspath(__file__))

def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("reproduce: %s failed (exit %d): %s" % (" ".join(cmd), p.returncode, p.stderr.strip()))
    return p.stdout


def scenario(name, base, frames, seed, extra):
    lines = ["name: %s" % name, "seed: %d" % seed] + base + ["trajectory:"] + ["  " + l for l in extra["trajectory"]]
    for section in ("scene", "noise", "outliers", "calibration_bias", "tracks"):
        if section in extra:
            lines += [section + ":"] + ["  " + l for l in extra[section]]
    return "\n".join(lines).replace("FRAMES", str(frames)) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_study_arguments(ap)
    ap.add_argument("--report-only", action="store_true", help="recompute the claims and the report from results.json")
    ap.add_argument("--kitti-real", default=os.path.join(HERE, "..", "..", "shared", "data", "kitti", "odometry_51"),
                    help="KITTI root with the real sequences 06 and 01 for section 9 (skipped when it does not exist; "
                         "default ../shared/data/kitti/odometry_51)")
    ap.add_argument("--no-tracks", action="store_true",
                    help="every pair an independent draw (the earlier reproduction), instead of feature tracks shared by "
                         "consecutive pairs (mean length 5.2 frames, measured on real KITTI 07 by tests/reference/opencv_tracks.py)")
    ap.add_argument("--tsukuba-moving-object", action="store_true",
                    help="put a moving object (a cluster of rows with their own motion) into the Tsukuba-like scene; "
                         "the real New Tsukuba scene is static, so the default has none")
    a = ap.parse_args()
    DEFAULTS.update(option_defaults(a.noisevo))
    # The paper's protocol (`protocol: paper`, docs/command-line.md#protocols): every run here has the isotropic
    # residual model and fixed hypotheses (the library's defaults are auto and the adaptive stop), so rows are
    # selected with them as the baseline.
    DEFAULTS["residual_noise"] = "isotropic"
    DEFAULTS["adaptive"] = False
    nv, out = a.noisevo, os.path.abspath(a.out)
    if a.report_only:
        R = json.load(open(os.path.join(out, "results.json")))
        R["claims"] = claims(R)
        json.dump(R, open(os.path.join(out, "results.json"), "w"), indent=1, default=float)
        write_report(R, a.report or os.path.join(out, "reproduction.md"), out)
        for c in R["claims"]:
            print("  [%s] %s" % ("holds" if c["holds"] else "DOES NOT HOLD", c["claim"]))
        sys.exit(1 if any(c["must_hold"] and not c["holds"] for c in R["claims"]) else 0)
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)
    q = a.quick
    kf, tf = (40, 40) if q else (400, 400)   # frames: KITTI-like 1 m/frame, Tsukuba-like 1 cm/frame
    trials = 8 if q else 40
    started = datetime.datetime.utcnow()
    R = {"command": " ".join(sys.argv), "seed": a.seed, "quick": q, "frames": {"kitti": kf, "tsukuba": tf}}
    R["version"] = run([nv, "--version"]).strip()

    # Scenarios. KITTI-like is the calibrated scene (scenarios/kitti_calibrated.yaml: the noise fitted to the real
    # KITTI pair, a calibration bias of realistic size, feature tracks, 30% outliers of three kinds). Beside it, as
    # stress tests, the earlier KITTI-like scenes: Laplace 0.5 px with the kitti_border_bias bias (20-100x a real
    # calibration's) and the same without bias. The KITTI-like runs use the LIBVISO2 weights, as the paper does.
    outliers_k = ["rate: 0.3", "weights: {uniform: 2, near_miss: 1, cluster: 1}", "cluster_translation_m: [0, 0, 1]",
                  "cluster_rotation_deg: 0", "cluster_radius_px: 120"]
    # New Tsukuba's scene is static (an office rendered around a moving camera): no moving object unless asked for.
    outliers_t = (["rate: 0.3", "weights: {uniform: 2, near_miss: 1, cluster: 1}", "cluster_translation_m: [0, 0, 0.01]",
                   "cluster_rotation_deg: 0", "cluster_radius_px: 60"] if a.tsukuba_moving_object else
                  ["rate: 0.3", "weights: {uniform: 2, near_miss: 1}"])
    R["tsukuba_moving_object"] = bool(a.tsukuba_moving_object)
    R["tracks"] = not a.no_tracks
    tracks = {} if a.no_tracks else {"tracks": ["mean_length: 5.2"]}
    car = ["type: car", "frames: FRAMES", "speed_mps: 10", "yaw_rate_amplitude_deg_s: 15"]
    noise = ["distribution: laplace", "sigma_px: 0.5"]
    bias = ["k1: -0.08", "right_rotation_deg: [0, 0.02, 0]"]
    calibrated = yaml.safe_load(open(os.path.join(HERE, "..", "scenarios", "kitti_calibrated.yaml")))
    calibrated["seed"] = a.seed
    calibrated["trajectory"]["frames"] = kf
    if a.no_tracks:
        calibrated.pop("tracks", None)
    scen = {
        "kitti": yaml.safe_dump(calibrated, sort_keys=False),
        "kitti_stress": scenario("kitti_like_stress_bias", ["rig: {preset: kitti}"], kf, a.seed,
                          {"trajectory": car, "noise": noise, "outliers": outliers_k, "calibration_bias": bias,
                           "scene": ["type: street"], **tracks}),
        "kitti_unbiased": scenario("kitti_like_unbiased", ["rig: {preset: kitti}"], kf, a.seed,
                                   {"trajectory": car, "noise": noise, "outliers": outliers_k, "scene": ["type: street"],
                                    **tracks}),
        "tsukuba": scenario("tsukuba_like", ["rig: {preset: tsukuba}"], tf, a.seed,
                            {"trajectory": ["type: handheld", "frames: FRAMES", "frame_rate_hz: 30", "step_m: 0.01",
                                            "rot_step_deg: 0.2"], "noise": noise, "outliers": outliers_t,
                             "scene": ["type: random", "min_depth_m: 1", "max_depth_m: 8"], **tracks}),
    }
    seqs = {}
    R["border_ratio"] = {}
    for name, text in scen.items():
        path = os.path.join(out, "scenarios", name + ".yaml")
        os.makedirs(os.path.dirname(path), exist_ok=True)
        open(path, "w").write(text)
        seq = os.path.join(out, "sequences", name)
        log = run([nv, "simulate", path, "--out", seq])
        R["border_ratio"][name] = float(re.search(r"border/centre ratio ([0-9.]+)", log).group(1))
        seqs[name] = seq
    lengths = {"kitti": "paper" if not q else "4,8,16", "kitti_stress": "paper" if not q else "4,8,16",
               "kitti_unbiased": "paper" if not q else "4,8,16",
               "tsukuba": "tsukuba" if not q else "0.05,0.1,0.2"}

    # Every VO run to do: (key, sequence, init name, flags).
    jobs = []
    def job(key, seq, init, extra, refine, weights):
        jobs.append((key, seq, init, extra, refine, weights))
    for seq in ("kitti", "kitti_stress", "tsukuba"):
        w = "viso2" if seq.startswith("kitti") else "none"
        for init, extra in INITS:
            for refine in ("none", "motion", "ba", "ba_noise"):
                job("%s|%s|%s|%s" % (seq, init, refine, w), seq, init, extra, refine, w)
        job("%s|viso2|none|%s" % (seq, w), seq, "viso2", {}, "none", w)
    for seq in ("kitti", "kitti_stress", "kitti_unbiased", "tsukuba"):
        for refine in ("motion", "ba"):
            for w in ("none", "viso2"):
                job("%s|msac|%s|%s" % (seq, refine, w), seq, "msac", {}, refine, w)
    # (10) The sliding window (K = 5) over the tracks against two-view and motion-only: every initialiser on the
    # calibrated scene (with the weights, as its other runs), MSAC on the unbiased stress scene.
    for init, extra in INITS:
        for refine in ("window", "window_noise"):
            job("kitti|%s|%s|viso2" % (init, refine), "kitti", init, extra, refine, "viso2")
    for refine in ("motion", "ba", "ba_noise", "window", "window_noise"):
        job("kitti_unbiased|msac|%s|none" % refine, "kitti_unbiased", "msac", {}, refine, "none")
    jobs = list({j[0]: j for j in jobs}.values())

    def do(j):
        key, seq, init, extra, refine, w = j
        est = os.path.join(out, "vo", key.replace("|", "_").replace("(", "").replace(")", "").replace("=", "") + ".txt")
        os.makedirs(os.path.dirname(est), exist_ok=True)
        base = init.split("(")[0]
        cmd = [nv, "vo", "--sequence", seqs[seq], "--init", base, "--refine", refine, "--weights", w,
               "--protocol", "paper", "--seed",
               str(a.seed), "--out", est, "--report", est + ".json"]
        for k, v in extra.items():
            cmd += ["--" + k, v]
        run(cmd)
        ev = json.loads(run([nv, "evaluate", "--gt", os.path.join(seqs[seq], "poses.txt"), "--est", est, "--lengths",
                             lengths[seq]]))
        rep = json.load(open(est + ".json"))
        pairs = rep["pairs"]
        return key, {"t_err_percent": ev["t_err_percent"], "r_err_deg_per_m": ev["r_err_deg_per_m"],
                     "segments": ev["segments"], "failed_pairs": rep["failed_pairs"],
                     "init_ms": sum(p["init_ms"] for p in pairs) / len(pairs),
                     "refine_ms": sum(p["refine_ms"] for p in pairs) / len(pairs),
                     "thresholds": [p.get("threshold_px") for p in pairs], "report": est + ".json", "est": est}
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        R["vo"] = dict(pool.map(do, jobs))

    # (6) Beyond the paper: pair-level sweeps against the CRLB; and the benefit of the weights against the bias size.
    sweeps = {
        "noise_level": ("noise.sigma_px", [0.25, 0.5, 1.0, 2.0] if q else [0.1, 0.25, 0.5, 1.0, 2.0, 3.0]),
        "outlier_rate": ("outliers.rate", [0.0, 0.3, 0.6] if q else [0.0, 0.2, 0.4, 0.6, 0.8]),
        "bias_size": ("calibration_bias.k1", [0.0, -0.00057, -0.01, -0.04, -0.08]),
    }
    R["sweeps"] = {}
    for name, (key, values) in sweeps.items():
        configs = ["{init: %s, refine: motion, protocol: paper}" % i for i in ("ransac", "msac", "mlesac", "acransac", "erode")] + \
                  ["{init: acransac, refine: ba, protocol: paper}"]
        if name == "bias_size":
            configs = ["{init: msac, refine: motion, protocol: paper}",
                       "{init: msac, refine: motion, weights: viso2, protocol: paper}",
                       "{init: msac, refine: ba, protocol: paper}",
                       "{init: msac, refine: ba, weights: viso2, protocol: paper}"]
        text = "name: %s\nbase: %s\nseed: %d\ntrials: %d\naxes:\n  - key: %s\n    values: %s\nconfigurations:\n  list:\n%s\n" % (
            name, os.path.join(out, "scenarios", "kitti_unbiased.yaml" if name != "bias_size" else "kitti.yaml"), a.seed,
            trials, key, json.dumps(values), "\n".join("    - " + c for c in configs))
        path = os.path.join(out, "sweeps", name + ".yaml")
        os.makedirs(os.path.dirname(path), exist_ok=True)
        open(path, "w").write(text)
        sdir = os.path.join(out, "sweeps", name)
        if os.path.exists(os.path.join(sdir, "sweep.yaml")) and open(os.path.join(sdir, "sweep.yaml")).read() != text:
            shutil.rmtree(sdir)
        run([nv, "sweep", path, "--out", sdir, "--threads", str(a.jobs)])
        R["sweeps"][name] = [dict(r) for r in csv.DictReader(open(os.path.join(sdir, "summary.csv")))]
        subprocess.run([sys.executable, os.path.join(HERE, "plot.py"), "sweep", sdir, "--out",
                        os.path.join(out, "figures", name)], capture_output=True)

    # (7) Beyond the paper: MAGSAC++, LO-RANSAC, PROSAC + SPRT and the exact stopping rule, from the shipped sweeps
    # (scenarios/sweeps/beyond_*.yaml) as they are (--quick: 20 trials per cell). The outlier sweep's timings are the
    # comparison: it runs on one thread.
    R["beyond"] = {}
    for name in ("beyond_noise", "beyond_outliers", "beyond_stopping", "beyond_efficiency"):
        src = os.path.join(HERE, "..", "scenarios", "sweeps", name + ".yaml")
        text = open(src).read().replace("base: ../kitti_like.yaml", "base: " + os.path.abspath(
            os.path.join(HERE, "..", "scenarios", "kitti_like.yaml")))
        if q:
            text = re.sub(r"^trials: \d+", "trials: 20", text, flags=re.M)
        path = os.path.join(out, "sweeps", name + ".yaml")
        open(path, "w").write(text)
        sdir = os.path.join(out, "sweeps", name)
        if os.path.exists(os.path.join(sdir, "sweep.yaml")) and open(os.path.join(sdir, "sweep.yaml")).read() != text:
            shutil.rmtree(sdir)
        run([nv, "sweep", path, "--out", sdir, "--threads", "1" if name == "beyond_outliers" else str(a.jobs)])
        R["beyond"][name] = [dict(r) for r in csv.DictReader(open(os.path.join(sdir, "summary.csv")))]

    # (8) The sensitivity study of each claim that does not reproduce (tools/sensitivity.py).
    R["sensitivity"] = sensitivity.study(nv, os.path.join(out, "sensitivity"), q, a.seed, a.jobs,
                                         fig_dir=os.path.join(out, "figures"))

    # (9) The same study on the real KITTI sequences 06 and 01 (tools/real_study.py; --quick: 06, frames 0-10).
    if os.path.isdir(os.path.join(a.kitti_real, "sequences")):
        R["real"] = real_study.strip(real_study.run_study(nv, a.kitti_real, os.path.join(out, "real"),
                                                          ["06"] if q else ["06", "01"], a.seed, a.jobs, q))
        os.makedirs(os.path.join(out, "figures"), exist_ok=True)
        for name in ("real_border.png", "real_configs.png"):  # beside the other figures (scripts/reproduce.sh copies them)
            shutil.copy(os.path.join(out, "real", "figures", name), os.path.join(out, "figures", name))

    # Figures of the sequences.
    fig = os.path.join(out, "figures")
    for name in ("kitti", "kitti_stress", "tsukuba"):
        subprocess.run([sys.executable, os.path.join(HERE, "plot.py"), "border", seqs[name], "--out", fig], capture_output=True)
    for name in ("kitti", "tsukuba"):
        subprocess.run([sys.executable, os.path.join(HERE, "plot.py"), "thresholds",
                        R["vo"]["%s|acransac|none|%s" % (name, "viso2" if name == "kitti" else "none")]["report"],
                        "--out", fig], capture_output=True)
    subprocess.run([sys.executable, os.path.join(HERE, "plot.py"), "costs", "--out", fig], capture_output=True)
    subprocess.run([sys.executable, os.path.join(HERE, "plot.py"), "trajectories", os.path.join(seqs["kitti"], "poses.txt"),
                    R["vo"]["kitti|acransac|ba|viso2"]["est"], R["vo"]["kitti|viso2|none|viso2"]["est"], "--out", fig],
                   capture_output=True)
    try:
        bars(R, fig)
    except Exception as e:  # figures are a convenience; the numbers are in results.json either way
        print("reproduce: bar charts skipped: %s" % e, file=sys.stderr)

    R["machine"] = {"host": platform.node(), "cpus": os.cpu_count(), "python": platform.python_version(),
                    "platform": platform.platform()}
    R["started_utc"] = started.strftime("%Y-%m-%dT%H:%M:%SZ")
    R["wall_seconds"] = (datetime.datetime.utcnow() - started).total_seconds()
    R["claims"] = claims(R)
    json.dump(R, open(os.path.join(out, "results.json"), "w"), indent=1, default=float)
    report = a.report or os.path.join(out, "reproduction.md")
    write_report(R, report, out)
    print("reproduce: %d VO runs, 9 sweeps and the sensitivity study in %.0f s; wrote %s, %s/results.json, %s/figures/" % (
        len(R["vo"]), R["wall_seconds"], report, out, out))
    bad = [c for c in R["claims"] if c["must_hold"] and not c["holds"]]
    for c in R["claims"]:
        print("  [%s] %s" % ("holds" if c["holds"] else "DOES NOT HOLD", c["claim"]))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
