"""The Python module against known answers, against the command line on the same seed, and its errors.

Run by CTest (python_test) with PYTHONPATH set to the build tree's python/ folder, NOISEVO_BIN the CLI and
NOISEVO_SOURCE the source tree.
"""
import json
import os
import subprocess

import numpy as np
import pytest

import noisevo

BIN = os.environ.get("NOISEVO_BIN", "noisevo")
SRC = os.environ.get("NOISEVO_SOURCE", ".")
EXACT = {"noise": {"sigma_px": 0.0}, "outliers": {"rate": 0.3}, "trajectory": {"frames": 5}}


def test_exact_data_gives_the_exact_motion_and_the_true_inliers():
    p = noisevo.simulate(EXACT, frame=2)
    assert p["matches"].shape == (1000, 6) and p["clean"].shape == (1000, 6) and p["point_prev"].shape == (1000, 3)
    assert abs(p["inlier"].mean() - 0.7) < 0.05
    assert np.array_equal(p["matches"][p["inlier"]], p["clean"][p["inlier"]])  # zero noise: measured = clean
    for init in ("ransac", "msac", "acransac", "magsacpp"):
        r = noisevo.estimate(p["matches"], p["rig"], init=init, refine="motion", seed=3)
        assert r["success"], r.get("failure")
        assert np.abs(np.array(r["R"]) - p["R"]).max() < 1e-9
        assert np.abs(np.array(r["t"]) - p["t"]).max() < 1e-9
    r = noisevo.estimate(p["matches"], p["rig"], init="msac", seed=3)
    assert r["inliers"] == list(np.flatnonzero(p["inlier"]))


def test_the_same_numbers_as_the_command_line(tmp_path):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(json.dumps({"noise": {"sigma_px": 0.7}, "trajectory": {"frames": 4}, "seed": 5}))
    subprocess.run([BIN, "simulate", str(scenario), "--out", str(tmp_path / "seq")], check=True, capture_output=True)
    csv = tmp_path / "seq" / "matches" / "000002.csv"
    cli = json.loads(subprocess.run([BIN, "estimate", "--calib", str(tmp_path / "seq" / "calib.txt"), "--matches",
                                     str(csv), "--init", "acransac", "--refine", "ba", "--seed", "9",
                                     "--image-size", "1241x376"], check=True, capture_output=True, text=True).stdout)
    names = open(csv).readline().strip().split(",")
    table = np.genfromtxt(csv, delimiter=",", skip_header=1, usecols=[names.index(c) for c in
                          ("ul_prev", "ur_prev", "v_prev", "ul", "ur", "v")])
    # The same rows as simulate() gives for the same scenario, pair and seed (the file has 10 decimals).
    p = noisevo.simulate(str(scenario), frame=2)
    assert np.abs(table - p["matches"]).max() < 1e-9
    py = noisevo.estimate(table, p["rig"], init="acransac", refine="ba", seed=9)
    for key in ("R", "t", "inliers", "iterations", "threshold_px", "success"):
        assert py[key] == cli[key], key
    assert py["refinement"]["inliers"] == cli["refinement"]["inliers"]


def test_user_errors_are_value_errors_with_the_cli_message(tmp_path):
    p = noisevo.simulate(EXACT, frame=1)
    with pytest.raises(ValueError, match="--init: 'lmeds' is not one of"):
        noisevo.estimate(p["matches"], p["rig"], init="lmeds")
    with pytest.raises(ValueError, match="unknown option 'thresold'"):
        noisevo.estimate(p["matches"], p["rig"], thresold=2)
    with pytest.raises(ValueError, match="matches: expected an N x 6 array"):
        noisevo.estimate(p["matches"][:, :5], p["rig"])
    with pytest.raises(ValueError, match="rig: "):
        noisevo.estimate(p["matches"], {"f": -1})
    with pytest.raises(ValueError, match="cannot be opened"):
        noisevo.simulate(str(tmp_path / "missing.yaml"))
    with pytest.raises(ValueError, match="noise.sigma_px"):
        noisevo.simulate({"noise": {"sigma_px": -1}})
    with pytest.raises(ValueError, match="frame: 9 is not a pair"):
        noisevo.simulate(EXACT, frame=9)
    # The CLI says the same for the same mistake (exit 2, one line).
    bad = subprocess.run([BIN, "estimate", "--calib", "/dev/null", "--matches", "/dev/null", "--init", "lmeds"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "--init: 'lmeds' is not one of" in bad.stderr


def test_a_sweep_returns_its_tables_as_dataframes(tmp_path):
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("name: tiny\nbase: %s/scenarios/kitti_like.yaml\nseed: 3\ntrials: 4\n"
                     "axes:\n  - key: noise.sigma_px\n    values: [0.5, 1.0]\n"
                     "configurations:\n  list:\n    - {init: msac, refine: motion}\n    - {init: magsacpp}\n" % SRC)
    results, summary = noisevo.sweep(str(sweep), str(tmp_path / "out"), threads=2)
    assert len(results) == 2 * 2 * 4 and len(summary) == 2 * 2
    assert {"config", "trans_err_m", "iterations", "init_ms"} <= set(results.columns)
    by = results.groupby("config")["trans_err_m"].mean()
    # refine unset: the library's default, motion; residual_noise unset: auto, propagated for these scorers
    assert by["msac+propagated~adaptive/motion"] < 0.02 and by["magsacpp+propagated~adaptive/motion"] < 0.02
    # One thread or two: the same numbers (timings aside).
    r1, _ = noisevo.sweep(str(sweep), str(tmp_path / "out1"), threads=1)
    assert np.array_equal(r1.sort_values(["cell", "config", "trial"])["trans_err_m"].to_numpy(),
                          results.sort_values(["cell", "config", "trial"])["trans_err_m"].to_numpy())
    with pytest.raises(ValueError):
        noisevo.sweep(str(tmp_path / "missing.yaml"), str(tmp_path / "out2"))


def test_the_example_runs(tmp_path):
    example = os.path.join(SRC, "tools", "python", "sweep_in_python.py")
    out = subprocess.run(["python3" if not os.path.exists("/usr/bin/python3") else "/usr/bin/python3", example,
                          "--out", str(tmp_path / "ex"), "--trials", "3", "--threads", "2"],
                         capture_output=True, text=True, env=dict(os.environ))
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "ex" / "trans_err_vs_sigma.png").stat().st_size > 1000
    assert "magsacpp+propagated~adaptive/motion" in out.stdout


# noisevo.testing: the known-answer kit from Python.
import noisevo.testing as nt  # noqa: E402


def perturbed(bias):
    """A fake estimator: the truth perturbed by N(bias, CRLB) in the tangent (efficiency 1, a known bias)."""
    def estimator(c):
        rng = np.random.default_rng(1000 + c["trial"])
        e = np.asarray(bias) + np.linalg.cholesky(c["crlb"]) @ rng.standard_normal(6)
        w = e[:3]
        a = np.linalg.norm(w)
        K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        dR = np.eye(3) + (np.sin(a) / a) * K + ((1 - np.cos(a)) / a ** 2) * K @ K if a > 0 else np.eye(3)
        return True, dR @ c["R"], dR @ c["t"] + e[3:], np.flatnonzero(c["inlier"])
    return estimator


def test_kit_cases_are_the_sweeps_trials():
    cs = nt.cases({"trajectory": {"frames": 5}}, 9)
    assert [c["frame"] for c in cs] == [1 + t % 4 for t in range(9)] and [c["trial"] for c in cs] == list(range(9))
    assert cs[3]["crlb"].shape == (6, 6) and np.all(np.linalg.eigvalsh(cs[3]["crlb"]) > 0)
    nt.assert_pose_near(cs[0]["R"], cs[0]["t"], cs[0], 1e-9, 1e-12)
    with pytest.raises(AssertionError, match="from the truth"):
        nt.assert_pose_near(cs[0]["R"], cs[0]["t"] + [0.01, 0, 0], cs[0], 0.1, 0.009)


def test_kit_measures_a_known_bias_and_covariance():
    cs = nt.cases({"trajectory": {"frames": 21}}, 300)
    s = nt.evaluate(cs, perturbed(np.zeros(6)))
    assert s["successes"] == 300
    nt.assert_bias_ci_contains_zero(s)
    assert 0.7 < s["efficiency_rot"] < 1.4 and 0.7 < s["efficiency_trans"] < 1.4, nt.describe(s)
    assert s["f1"] == 1.0
    with pytest.raises(AssertionError, match="outside their CI"):
        nt.assert_bias_ci_contains_zero(nt.evaluate(cs, perturbed([0, 0, 0, 1e-3, 0, 0])))


def test_kit_on_noisevos_msac_and_bundle_adjustment():
    def msac_ba(c):
        r = noisevo.estimate(c["matches"], c["rig"], init="msac", refine="ba", seed=c["trial"] + 1)
        return r["success"], r["R"], r["t"], r["refinement"]["inliers"] if r["success"] else None
    s = nt.evaluate(nt.cases({"trajectory": {"frames": 21}}, 100), msac_ba)
    assert s["successes"] == 100
    nt.assert_bias_ci_contains_zero(s)
    nt.assert_efficiency_at_least(s, 0.8)  # measured 1.02 over 200 cases (docs/noise-models.md)
    nt.assert_f1_at_least(s, 0.98)


def test_tracks_share_a_frames_measurement_between_consecutive_pairs():
    sc = {"trajectory": {"frames": 8}, "tracks": {"mean_length": 5.2}}  # 700 tracked rows a pair, ~60% continue
    a, b = noisevo.simulate(sc, frame=3), noisevo.simulate(sc, frame=4)
    curr = {t: row[3:] for t, row in zip(a["track"], a["matches"]) if t >= 0}
    shared = [(row[:3], curr[t]) for t, row in zip(b["track"], b["matches"]) if t in curr]
    assert len(shared) > 300
    assert all(np.array_equal(p, c) for p, c in shared)
    assert np.all(noisevo.simulate({"trajectory": {"frames": 8}}, frame=3)["track"] == -1)


def test_the_library_numbers_bound_for_the_scripts():
    """two_view_residuals, pair_errors and describe are the library's own (the scripts compute none of them again):
    exact rows under the true motion have residual 0 and their true point; a trajectory against itself has error 0, and
    one shifted by 10 mm a pair has 10 mm; describe has numpy's median and the Student-t CI."""
    import scipy.stats
    p = noisevo.simulate({"noise": {"sigma_px": 0}, "outliers": {"rate": 0}}, frame=1)
    X = np.eye(4)
    X[:3, :3], X[:3, 3] = p["R"], p["t"]
    r = noisevo.two_view_residuals(p["clean"], p["rig"], X)
    assert r["ok"].all() and np.abs(r["residual"]).max() < 1e-6
    assert np.abs(r["point"] - p["point_prev"]).max() < 1e-6 * np.abs(p["point_prev"]).max()
    with pytest.raises(ValueError, match="curr_from_prev: not a finite rigid transform"):
        noisevo.two_view_residuals(p["clean"], p["rig"], 2 * X)
    poses = []
    for k in range(5):
        T = np.eye(4)
        T[:3, 3] = [0, 0, 1.0 * k]
        poses.append(T)
    same = noisevo.pair_errors(poses, poses)
    assert same["trans_mm"].tolist() == [0] * 4 and same["rot_deg"].tolist() == [0] * 4
    shifted = [T.copy() for T in poses]
    for k, T in enumerate(shifted):
        T[0, 3] = 0.01 * k  # each pair steps 10 mm sideways too
    e = noisevo.pair_errors(poses, shifted)
    assert np.allclose(e["trans_mm"], 10) and np.allclose(e["step_ratio"], np.hypot(1, 0.01))
    x = np.array([3.0, 1.0, 4.0, 1.5])
    d = noisevo.describe(x)
    assert d["n"] == 4 and d["median"] == np.median(x) and d["mean"] == pytest.approx(x.mean())
    assert d["ci95"] == pytest.approx(scipy.stats.t.ppf(0.975, 3) * x.std(ddof=1) / 2, rel=1e-12)
    one = noisevo.describe(np.array([2.0]))
    assert one["median"] == 2.0 and one["sd"] is None and one["ci95"] is None
    assert noisevo.describe(np.array([]))["median"] is None
    assert noisevo.describe(np.array([1.0, np.nan, 2.0]))["median"] is None  # numpy: nan
    with pytest.raises(ValueError, match="estimate: 2 poses, truth 5"):
        noisevo.pair_errors(poses, poses[:2])
