"""scenarios/kitti_measured.yaml and scenarios/euroc_measured.yaml against the real images they were fitted to
(../shared/data): each is remade by its own command (scripts/fit_real_noise.sh), and rows simulated from it
reproduce the measured statistics of vL - vR about the row offset (robust sigma, q95, q99 of the core and the
gross share beyond the cut) within 3 standard errors of the difference (the measurement's bootstrap SE and the
simulation's, scaled by the sample sizes). The statistics are recomputed here with numpy, independently of the
C++ that fitted them."""
import json
import math
import os
import subprocess

import numpy as np
import pytest
import yaml

import noisevo

BIN = os.environ.get("NOISEVO_BIN", "noisevo")
SRC = os.environ.get("NOISEVO_SOURCE", ".")
DATA = os.environ.get("NOISEVO_SHARED_DATA", os.path.join(SRC, "..", "shared", "data"))
needs_data = pytest.mark.skipif(not os.path.isdir(DATA), reason="../shared/data is absent: the real images are needed")
CUT = 5.0


def stats(d, cut=CUT):
    """As sim/eval/noise_fit.cc defines them: median of |d| < cut, then the core |d - median| < cut."""
    med = np.median(d[np.abs(d) < cut])
    dev = np.abs(d - med)
    core = dev[dev < cut]
    return {"robust_sigma": 1.4826 * np.quantile(core, 0.5), "q95": np.quantile(core, 0.95),
            "q99": np.quantile(core, 0.99), "gross_rate": 1 - len(core) / len(d)}


def run(*args):
    subprocess.run([BIN, *args], check=True, capture_output=True, text=True)


def numbers(node, prefix=""):
    """Every number of a parsed scenario, by its dotted key."""
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            out.update(numbers(v, prefix + str(k) + "."))
        return out
    if isinstance(node, list):
        out = {}
        for i, v in enumerate(node):
            out.update(numbers(v, prefix + str(i) + "."))
        return out
    return {prefix[:-1]: node} if isinstance(node, (int, float)) and not isinstance(node, bool) else {}


def make_csvs(name, tmp):
    if name == "kitti":
        pair = os.path.join(DATA, "kitti", "seq00_stereo_pair")
        run("stereo-stats", "--left", os.path.join(pair, "left.png"), "--right", os.path.join(pair, "right.png"),
            "--csv", str(tmp / "stereo.csv"))
        return ["--stereo", str(tmp / "stereo.csv"), "--base", os.path.join(SRC, "scenarios", "kitti_like.yaml")]
    run("euroc-stats", "--euroc", os.path.join(DATA, "euroc", "V1_01_micro"), "--csv", str(tmp / "stereo.csv"),
        "--temporal-csv", str(tmp / "temporal.csv"))
    return ["--stereo", str(tmp / "stereo.csv"), "--temporal", str(tmp / "temporal.csv"),
            "--base", os.path.join(SRC, "scenarios", "euroc_like.yaml")]


@needs_data
@pytest.mark.parametrize("name", ["kitti", "euroc"])
def test_a_measured_scenario_is_remade_by_its_command_and_reproduces_the_real_statistics(tmp_path, name):
    shipped_path = os.path.join(SRC, "scenarios", name + "_measured.yaml")
    args = make_csvs(name, tmp_path)
    run("fit-noise", *args, "--name", name + "_measured", "--out", str(tmp_path / "remade.yaml"),
        "--report", str(tmp_path / "report.json"))
    shipped = numbers(yaml.safe_load(open(shipped_path)))
    remade = numbers(yaml.safe_load(open(tmp_path / "remade.yaml")))
    assert shipped.keys() == remade.keys()
    for key in shipped:  # the same images through the same code: equal up to the last digits of A-KAZE's sub-pixel
        assert remade[key] == pytest.approx(shipped[key], rel=1e-3, abs=1e-5), key

    report = json.load(open(tmp_path / "report.json"))
    measured, se = report["about_row_offset"], report["about_row_offset_standard_error"]
    scenario = yaml.safe_load(open(shipped_path))
    frames = scenario["trajectory"]["frames"]
    d = []
    for trial in range(3):
        for k in range(1, frames):
            c = noisevo.simulate(shipped_path, frame=k, trial=trial)
            e = c["matches"] - c["clean"]
            row = e[:, 0] - e[:, 1]  # two detections of one measurement, which share its scale, as vL - vR does
            row[~c["inlier"]] = np.inf  # an outlier is a gross error
            d.append(row)
    d = np.concatenate(d)
    simulated = stats(d)
    scale = math.sqrt(1 + measured["n"] / len(d))  # the simulation's SE, as the measurement's at its size
    for key in ("robust_sigma", "q95", "q99", "gross_rate"):
        bound = 3 * se[key] * scale
        assert abs(simulated[key] - measured[key]) <= bound, \
            "%s: simulated %.4f, measured %.4f +- %.4f (bound %.4f)" % (key, simulated[key], measured[key], se[key], bound)


@needs_data
def test_the_simulators_bias_model_predicts_what_injected_calibration_errors_do_to_real_images(tmp_path):
    """Each error is put into EuRoC's calibration at rectification; the same real detections, re-rectified, show
    a change of the disparity and of vL - vR at the side and centre columns, which the simulator's bias model
    (sim/true_camera.h, with the equivalent bias of sim/calibration_error.h) must predict within 0.07 px or 15%
    of the real change, whichever is larger."""
    injections = ["k1=0.01", "k1=-0.005", "roll_deg=0.05", "yaw_deg=0.05", "pitch_deg=0.05", "baseline_rel=0.005",
                  "cx_px=0.5", "cy_px=0.5"]
    args = ["euroc-stats", "--euroc", os.path.join(DATA, "euroc", "V1_01_micro"), "--last", "15",
            "--injection-csv", str(tmp_path / "injections.csv")]
    for i in injections:
        args += ["--inject", i]
    run(*args)
    import pandas as pd
    table = pd.read_csv(tmp_path / "injections.csv").set_index("injection")
    assert list(table.index) == ["none"] + injections
    for name, row in table.iterrows():
        for what in ("disparity_change_border", "disparity_change_centre", "dv_change_border", "dv_change_centre"):
            real, predicted = row[what], row["predicted_" + what]
            assert abs(predicted - real) <= max(0.07, 0.15 * abs(real)), "%s %s: real %.3f, predicted %.3f" % (
                name, what, real, predicted)
    # The injections do what they are meant to, on real pixels: a roll tilts the rows across the image, a yaw
    # and a right principal point move the disparity, a k1 the disparity at the sides, a baseline no pixel.
    assert table.loc["roll_deg=0.05", "dv_change_border"] > 0.2
    assert table.loc["yaw_deg=0.05", "disparity_change_centre"] > 0.3
    assert table.loc["k1=0.01", "disparity_change_border"] < -0.4
    assert abs(table.loc["baseline_rel=0.005", "disparity_change_border"]) < 1e-3


@needs_data
def test_vo_on_the_real_euroc_pairs_agrees_with_an_opencv_pnp_between_the_end_frames(tmp_path):
    """noisevo's VO chained over pairs 0..20 of EuRoC (its reader, rectification, A-KAZE front end, MSAC + BA)
    against a second implementation: OpenCV from Python rectifies frames 0 and 20 from sensor.yaml itself, matches
    A-KAZE features, triangulates frame 0 and solves PnP (RANSAC + LM) for frame 20. The rig barely moves (about
    1 mm); the chained VO's per-frame jitter (about 0.2 mm, a random walk over 20 steps) bounds the agreement."""
    import cv2
    run("euroc-stats", "--euroc", os.path.join(DATA, "euroc", "V1_01_micro"), "--last", "20", "--vo", "msac/ba",
        "--vo-csv", str(tmp_path / "vo.csv"))
    import pandas as pd
    vo = pd.read_csv(tmp_path / "vo.csv").iloc[0]
    assert vo["failed"] == 0 and vo["median_step_mm"] < 0.5

    root = os.path.join(DATA, "euroc", "V1_01_micro", "mav0")
    def camera(name):
        text = open(os.path.join(root, name, "sensor.yaml")).read().replace("%YAML:1.0", "")
        y = yaml.safe_load(text)
        fu, fv, cu, cv = y["intrinsics"]
        return (np.array([[fu, 0, cu], [0, fv, cv], [0, 0, 1.0]]), np.array(y["distortion_coefficients"]),
                np.array(y["T_BS"]["data"]).reshape(4, 4), [os.path.join(root, name, "data", l.split(",")[1].strip())
                                                            for l in open(os.path.join(root, name, "data.csv"))
                                                            if not l.startswith("#")])
    K0, D0, T0, left = camera("cam0")
    K1, D1, T1, right = camera("cam1")
    T = np.linalg.inv(T1) @ T0
    size = (752, 480)
    R1, R2, P1, P2, _, _, _ = cv2.stereoRectify(K0, D0, K1, D1, size, T[:3, :3], T[:3, 3],
                                                flags=cv2.CALIB_ZERO_DISPARITY, alpha=0)
    maps = [cv2.initUndistortRectifyMap(K, D, R, P, size, cv2.CV_32FC1) for K, D, R, P in
            ((K0, D0, R1, P1), (K1, D1, R2, P2))]
    def rectified(i):
        return [cv2.remap(cv2.imread(p[i], cv2.IMREAD_GRAYSCALE), *m, cv2.INTER_LINEAR)
                for p, m in ((left, maps[0]), (right, maps[1]))]
    akaze = cv2.AKAZE_create()
    bf = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=True)
    (l0, r0), (l20, _) = rectified(0), rectified(20)
    kl, dl = akaze.detectAndCompute(l0, None)
    kr, dr = akaze.detectAndCompute(r0, None)
    f, cx, cy, B = P1[0, 0], P1[0, 2], P1[1, 2], -P2[0, 3] / P2[0, 0]
    points, descriptors = [], []
    for m in bf.match(dl, dr):
        (ul, vl), (ur, vr) = kl[m.queryIdx].pt, kr[m.trainIdx].pt
        if abs(vl - vr) <= 1 and 1 < ul - ur < 200:
            z = f * B / (ul - ur)
            points.append(((ul - cx) * z / f, (vl - cy) * z / f, z))
            descriptors.append(dl[m.queryIdx])
    k20, d20 = akaze.detectAndCompute(l20, None)
    temporal = bf.match(np.array(descriptors), d20)
    obj = np.array([points[m.queryIdx] for m in temporal])
    img = np.array([k20[m.trainIdx].pt for m in temporal])
    Kr = np.array([[f, 0, cx], [0, f, cy], [0, 0, 1]])
    cv2.setRNGSeed(1)
    ok, rvec, tvec, inliers = cv2.solvePnPRansac(obj, img, Kr, None, reprojectionError=1.0, iterationsCount=2000,
                                                 flags=cv2.SOLVEPNP_P3P)
    assert ok and len(inliers) > 50
    rvec, tvec = cv2.solvePnPRefineLM(obj[inliers.ravel()], img[inliers.ravel()], Kr, None, rvec, tvec)
    end_mm, end_deg = 1000 * np.linalg.norm(tvec), math.degrees(np.linalg.norm(rvec))
    print("first->last: noisevo %.2f mm %.3f deg, OpenCV PnP %.2f mm %.3f deg" % (vo["end_mm"], vo["end_deg"], end_mm, end_deg))
    # Measured: 0.44 | 0.25 mm and 0.062 | 0.061 deg. The rotation is the signal here (6x its 0.01-deg jitter): it
    # must agree to 0.005 deg and be there (a zero motion fails); the sub-mm translation is within the chained
    # VO's random walk (0.2 mm a step over 20 steps, about 0.9 mm), bounded at 0.5 mm, and below 1.5 mm each.
    assert abs(vo["end_deg"] - end_deg) < 0.005 and vo["end_deg"] > 0.03 and end_deg > 0.03
    assert abs(vo["end_mm"] - end_mm) < 0.5 and vo["end_mm"] < 1.5 and end_mm < 1.5
