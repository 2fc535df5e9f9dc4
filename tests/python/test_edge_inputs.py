"""Python's side of the edge inputs (issue 28): a wrong type is a TypeError naming the option, a bad value a
ValueError naming it, and no input is answered with a success it cannot support."""
import numpy as np
import pytest

import noisevo

EXACT = {"noise": {"sigma_px": 0.0}, "outliers": {"rate": 0.3}, "trajectory": {"frames": 4}}
RIG = {"f": 718.856, "cx": 607.1928, "cy": 185.2157, "baseline": 0.5372}


@pytest.fixture(scope="module")
def pair():
    return noisevo.simulate(EXACT, frame=1)


@pytest.mark.parametrize("kw, name", [
    ({"threshold": "abc"}, "threshold"), ({"iterations": 1.5}, "iterations"), ({"init": 5}, "init"),
    ({"adaptive": "yes"}, "adaptive"), ({"adaptive": 1}, "adaptive"), ({"threshold": True}, "threshold"),
    ({"seed": 2.0}, "seed"), ({"sprt": None}, "sprt"), ({"refine": ["ba"]}, "refine"),
    ({"residual_noise": 1}, "residual_noise"),
])
def test_a_wrong_type_is_a_type_error_naming_the_option(pair, kw, name):
    with pytest.raises(TypeError, match=r"^%s: expects" % name):
        noisevo.estimate(pair["matches"], pair["rig"], **kw)


def test_a_wrong_rig_type_is_a_type_error_naming_the_key(pair):
    with pytest.raises(TypeError, match=r"rig\['f'\]: expects a number, got str"):
        noisevo.estimate(pair["matches"], dict(RIG, f="abc"))


def test_numpy_scalars_are_accepted_where_their_kind_fits(pair):
    r = noisevo.estimate(pair["matches"], pair["rig"], iterations=np.int64(200), threshold=np.float64(2.0),
                         seed=np.uint32(3), adaptive=np.bool_(False))
    assert r["success"] and r["iterations"] == 200


@pytest.mark.parametrize("kw, text", [
    ({"iterations": 0}, "iterations"), ({"iterations": 10**12}, "iterations"), ({"seed": -1}, "seed"),
    ({"threshold": 1e6}, "--threshold: must be in"), ({"sigma_max": 1000.0, "init": "magsacpp"}, "--sigma-max: must be in"),
    ({"threshold": float("nan")}, "threshold"), ({"confidence": float("inf")}, "confidence"),
])
def test_an_out_of_range_value_is_a_value_error_naming_it(pair, kw, text):
    with pytest.raises(ValueError, match=text):
        noisevo.estimate(pair["matches"], pair["rig"], **kw)


@pytest.mark.parametrize("missing", ["f", "cx", "cy", "baseline"])
def test_a_rig_states_its_geometry_no_kitti_defaults(pair, missing):
    rig = {k: v for k, v in RIG.items() if k != missing}
    with pytest.raises(ValueError, match="rig: '%s' is required" % missing):
        noisevo.estimate(pair["matches"], rig)
    with pytest.raises(ValueError, match="rig: 'f' is required"):
        noisevo.estimate(pair["matches"], {})


def test_the_image_size_defaults_to_twice_the_principal_point(pair):
    rig = {k: pair["rig"][k] for k in ("f", "cx", "cy", "baseline")}
    a = noisevo.estimate(pair["matches"], rig, init="acransac", seed=2)
    size = dict(rig, width=round(2 * rig["cx"]), height=round(2 * rig["cy"]))
    b = noisevo.estimate(pair["matches"], size, init="acransac", seed=2)
    assert a["t"] == b["t"] and a["threshold_px"] == b["threshold_px"]


def test_distances_negative_or_infinite_are_refused_nan_is_unknown(pair):
    n = len(pair["matches"])
    for bad in (-5.0, float("inf")):
        d = np.full(n, 10.0)
        d[7] = bad
        with pytest.raises(ValueError, match="distance: row 7"):
            noisevo.estimate(pair["matches"], pair["rig"], distance=d, sampling="prosac")
    d = np.full(n, 10.0)
    d[7] = np.nan
    with pytest.raises(ValueError, match="--sampling prosac: 1 of %d rows have no descriptor distance" % n):
        noisevo.estimate(pair["matches"], pair["rig"], distance=d, sampling="prosac")
    r = noisevo.estimate(pair["matches"], pair["rig"], distance=np.arange(n, dtype=float), sampling="prosac")
    assert r["success"]
    with pytest.raises(ValueError, match="--sampling prosac"):
        noisevo.estimate(pair["matches"], pair["rig"], sampling="prosac")


def test_erode_on_one_or_two_distinct_points_fails(pair):
    for rows in (np.repeat(pair["matches"][:1], 300, axis=0), np.tile(pair["matches"][:2], (150, 1))):
        for init in ("erode", "viso2", "msac"):
            r = noisevo.estimate(rows, pair["rig"], init=init)
            assert not r["success"], (init, r["t"])


def test_numpy_values_in_a_scenario_dict():
    p = noisevo.simulate({"trajectory": {"frames": np.int64(4)}, "noise": {"sigma_px": np.float64(0.5)},
                          "seed": np.uint64(3)}, frame=np.int64(2) * 1)
    assert p["frames"] == 4
    with pytest.raises(TypeError, match="scenario: a value of type object"):
        noisevo.simulate({"trajectory": {"frames": object()}})


def test_the_propagated_residual_noise_keeps_exact_data_exact(pair):
    # Issue 25: each row whitened by its covariance propagated from both frames; exact data stay exact, and the
    # JSON says which model scored the rows.
    for refine in ("none", "motion"):
        r = noisevo.estimate(pair["matches"], pair["rig"], residual_noise="propagated", refine=refine)
        assert r["success"] and r["residual_noise"] == "propagated"
        assert np.abs(np.array(r["R"]) - pair["R"]).max() < 1e-9
        assert np.abs(np.array(r["t"]) - pair["t"]).max() < 1e-9
    with pytest.raises(ValueError, match="residual-noise|residual_noise"):
        noisevo.estimate(pair["matches"], pair["rig"], residual_noise="anisotropic")


def test_numpy_scalars_seeds_trials_and_threads_as_documented(tmp_path):
    """docs/python.md: every numpy float and int width is a number; seed and trial are whole numbers in
    [0, 2^64 - 1], none wrapped or clamped; a bool is not a count of threads."""
    p = noisevo.simulate({"trajectory": {"frames": 3}, "scene": {"points_per_pair": 200}}, frame=1)
    for threshold in (np.float16(2.0), np.float32(2.0), np.float64(2.0), np.int32(2)):
        r = noisevo.estimate(p["matches"], p["rig"], threshold=threshold, refine="none")
        assert r["success"] and r["threshold_px"] == 2.0, (type(threshold), r["threshold_px"])
    top = noisevo.estimate(p["matches"], p["rig"], seed=2**64 - 1, refine="none")
    assert top["seed"] == 2**64 - 1
    with pytest.raises(ValueError, match="seed"):
        noisevo.estimate(p["matches"], p["rig"], seed=2**64)
    with pytest.raises(ValueError, match="trial"):
        noisevo.simulate(None, trial=-1)
    assert noisevo.simulate({"trajectory": {"frames": 3}}, trial=2**64 - 1)["trial"] == 2**64 - 1
    with pytest.raises(TypeError, match="frame"):
        noisevo.simulate(None, frame=True)
    with pytest.raises(TypeError, match="threads"):
        noisevo.sweep("/nonexistent.yaml", str(tmp_path / "o"), threads=True)
