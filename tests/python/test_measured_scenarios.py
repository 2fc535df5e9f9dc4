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
    (sim/true_camera.h, with the equivalent bias of tools/cmd_real_noise.cc) must predict within 0.07 px or 15%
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
