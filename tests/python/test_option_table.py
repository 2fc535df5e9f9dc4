"""The option table (estimators/options/estimator_options.h) and every front end derived from it (issue 26).

Every option in `noisevo options --json` is a flag of `estimate` and `vo`, a key a sweep configuration accepts, a
Python keyword, and a field of the JSON's "options"; a value set through any of them reads back the same in the echo;
docs/command-line.md holds the table as `noisevo options --markdown` prints it."""
import json
import os
import re
import subprocess

import numpy as np
import pytest

import noisevo
from applicability import as_flags, needs_a_sequence, where_it_applies

BIN = os.environ.get("NOISEVO_BIN", "noisevo")
SRC = os.environ.get("NOISEVO_SOURCE", ".")

# A value other than the default for each option; it is set where it has an effect (its applicability in the table,
# tests/python/applicability.py). Unlisted numbers are doubled, unlisted ints doubled, bools flipped, choices the
# first other value.
OTHER = {"confidence": 0.99, "acransac_max_threshold": 10.0, "iterations": 300, "init": "ransac", "refine": "ba"}
SKIP_VALUE = {"sampling"}  # prosac needs a descriptor distance per row: tests/prosac_sprt_test.cc


def run(*args, check=True):
    return subprocess.run([BIN, *args], capture_output=True, text=True, check=check)


@pytest.fixture(scope="module")
def table():
    return json.loads(run("options", "--json").stdout)


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    d = tmp_path_factory.mktemp("pair")
    (d / "s.yaml").write_text(json.dumps({"trajectory": {"frames": 3}, "seed": 5, "scene": {"points_per_pair": 300}}))
    run("simulate", str(d / "s.yaml"), "--out", str(d / "seq"))
    return d / "seq" / "calib.txt", d / "seq" / "matches" / "000001.csv"


def other_value(o):
    if o["name"] in OTHER:
        return OTHER[o["name"]]
    if o["type"] == "bool":
        return not o["default"]
    if o["type"] in ("int", "number"):
        return o["default"] * 2
    return next(v for v in o["values"] if v != o["default"])


def as_text(v):
    return ("true" if v else "false") if isinstance(v, bool) else str(v)


def test_the_table_is_whole_and_python_sees_the_same(table):
    names = [o["name"] for o in table]
    assert len(names) == len(set(names)) and len(names) >= 30
    assert noisevo.options() == table
    for o in table:
        assert o["flag"] == "--" + o["name"].replace("_", "-") and o["help"] and o["applies_to"]
        assert set(o["applies"]) == {"init", "refine", "needs", "or_when"}
        assert (o["applies_to"] == "all") == (not any(o["applies"].values())), o["name"]
        assert o["type"] in ("bool", "int", "number", "choice")
        assert (o["type"] == "choice") == bool(o["values"])
        if o["type"] == "choice":
            assert o["default"] in o["values"]
    # The defaults are the library's: the refinement is motion, the initialiser MSAC at T = 2 px, 1000 samples.
    d = {o["name"]: o["default"] for o in table}
    assert (d["init"], d["refine"], d["threshold"], d["iterations"], d["acransac_max_threshold"]) == \
        ("msac", "motion", 2, 1000, None)


def test_docs_hold_the_table_as_generated(table):
    doc = open(os.path.join(SRC, "docs", "command-line.md")).read()
    block = re.search(r"<!-- options:begin -->\n(.*?)<!-- options:end -->", doc, re.S)
    assert block, "docs/command-line.md has no options block"
    assert block.group(1) == run("options", "--markdown").stdout, \
        "docs/command-line.md's option table is stale: paste `noisevo options --markdown` between its markers"


@pytest.mark.parametrize("command", ["estimate", "vo"])
def test_every_option_is_a_flag(table, command):
    text = run(command, "--help").stdout
    flags = set(re.findall(r"^\s+(--[a-z0-9-]+)", text, re.M))
    assert {o["flag"] for o in table} <= flags, sorted({o["flag"] for o in table} - flags)


def test_every_option_is_a_sweep_key(table, tmp_path):
    items = []
    for o in table:
        item = {"name": "c_" + o["name"], o["name"]: o["default"] if o["default"] is not None else float("inf")}
        items.append(item)
    text = "name: keys\ntrials: 1\noverrides: {trajectory.frames: 3}\nconfigurations:\n  list:\n"
    for item in items:
        text += "    - {" + ", ".join("%s: %s" % (k, ".inf" if v == float("inf") else as_text(v)) for k, v in item.items()) + "}\n"
    (tmp_path / "keys.yaml").write_text(text)
    r = run("sweep", str(tmp_path / "keys.yaml"), "--check", check=False)
    assert r.returncode == 0, r.stderr


def test_a_value_reads_back_the_same_through_every_front_end(table, pair, tmp_path):
    calib, matches = pair
    p = noisevo.simulate({"trajectory": {"frames": 3}, "scene": {"points_per_pair": 300}}, frame=1)
    base = run("estimate", "--calib", str(calib), "--matches", str(matches), "--iterations", "200")
    echo = json.loads(base.stdout)["options"]
    assert set(echo) == {o["name"] for o in table}
    sweep_items = []
    sequence = os.path.dirname(calib)
    for o in table:
        if o["name"] in SKIP_VALUE:
            continue
        v = other_value(o)
        extra = {k: x for k, x in where_it_applies(o).items() if k != o["name"]}
        if o["name"] != "iterations":
            extra.setdefault("iterations", 200)
        if needs_a_sequence(o):  # a window's option: read back through vo's report
            report = tmp_path / ("%s.json" % o["name"])
            r = run("vo", "--sequence", sequence, "--out", str(tmp_path / "vo.txt"), "--report", str(report),
                    "%s=%s" % (o["flag"], as_text(v)), *as_flags(extra), check=False)
            assert r.returncode == 0, (o["name"], r.stderr)
            assert json.load(open(report))["options"][o["name"]] == v, o["name"]
            continue
        r = run("estimate", "--calib", str(calib), "--matches", str(matches), "%s=%s" % (o["flag"], as_text(v)),
                *as_flags(extra), check=False)
        assert r.returncode == 0, (o["name"], r.stderr)
        got = json.loads(r.stdout)["options"][o["name"]]
        assert got == v, (o["name"], got, v)
        py = noisevo.estimate(p["matches"], p["rig"], **{o["name"]: v}, **extra)
        assert py["options"][o["name"]] == v, (o["name"], py["options"][o["name"]], v)
        sweep_items.append((o["name"], v, extra))
    # And through a sweep: the option columns of results.csv hold the same values.
    text = "name: values\ntrials: 1\noverrides: {trajectory.frames: 3, scene.points_per_pair: 200}\nconfigurations:\n  list:\n"
    for name, v, extra in sweep_items:
        keys = {name: v, **extra}
        text += "    - {name: c_%s, %s}\n" % (name, ", ".join("%s: %s" % (k, as_text(x)) for k, x in keys.items()))
    (tmp_path / "values.yaml").write_text(text)
    r = run("sweep", str(tmp_path / "values.yaml"), "--out", str(tmp_path / "out"), "--threads", "2", check=False)
    assert r.returncode == 0, r.stderr
    import csv
    rows = {row["config"]: row for row in csv.DictReader(open(tmp_path / "out" / "results.csv"))}
    for name, v, _ in sweep_items:
        assert rows["c_" + name]["option." + name] == as_text(v).replace("True", "true").replace("False", "false") \
            or float(rows["c_" + name]["option." + name]) == float(v), (name, rows["c_" + name]["option." + name], v)


def test_a_value_given_twice_or_of_the_wrong_type_is_refused_naming_it(pair):
    calib, matches = pair
    r = run("estimate", "--calib", str(calib), "--matches", str(matches), "--lo", "--lo", check=False)
    assert r.returncode == 2 and "--lo: given twice" in r.stderr, r.stderr
    r = run("estimate", "--calib", str(calib), "--matches", str(matches), "--lo=maybe", check=False)
    assert r.returncode == 2 and "--lo: 'maybe' is not true or false" in r.stderr, r.stderr
    r = run("estimate", "--calib", str(calib), "--matches", str(matches), "--magsac-irls-iterations", "1.5", check=False)
    assert r.returncode == 2 and "--magsac-irls-iterations: '1.5' is not a whole number" in r.stderr, r.stderr
    r = run("estimate", "--calib", str(calib), "--matches", str(matches), "--refine-tolerance", "2", check=False)
    assert r.returncode == 2 and "--refine-tolerance: must be in (0, 1)" in r.stderr, r.stderr
    p = noisevo.simulate({"trajectory": {"frames": 3}, "scene": {"points_per_pair": 300}}, frame=1)
    with pytest.raises(TypeError, match="mlesac_em_iterations"):
        noisevo.estimate(p["matches"], p["rig"], mlesac_em_iterations=2.5)
    with pytest.raises(ValueError, match="--autodiff: applies to refine other than none, with backend=ceres; not with "
                                         "backend=gauss_newton"):
        noisevo.estimate(p["matches"], p["rig"], autodiff=True)
    with pytest.raises(ValueError, match="--sigma: applies to init mlesac amlesac; not to init msac"):
        noisevo.estimate(p["matches"], p["rig"], sigma=2.0)


def test_max_reclassifications_bounds_the_two_view_rounds():
    # The option added to show the table's cost (one field, one row, the algorithm): 0 keeps the initialiser's
    # inliers through the refinement, as --classification paper does; the default re-classifies.
    p = noisevo.simulate({"trajectory": {"frames": 3}, "noise": {"sigma_px": 1.0}}, frame=1)
    none = noisevo.estimate(p["matches"], p["rig"], init="ransac", refine="motion", max_reclassifications=0, seed=2)
    paper = noisevo.estimate(p["matches"], p["rig"], init="ransac", refine="motion", classification="paper", seed=2)
    again = noisevo.estimate(p["matches"], p["rig"], init="ransac", refine="motion", seed=2)
    assert none["refinement"]["reclassifications"] == 0 and none["refinement"]["inliers"] == none["inliers"]
    assert none["t"] == paper["t"] and none["refinement"]["inliers"] == paper["refinement"]["inliers"]
    assert again["refinement"]["inliers"] != again["inliers"]  # far points' true inliers come back
    assert 1 <= again["refinement"]["reclassifications"] <= 4


def test_rows_are_selected_by_their_option_columns(tmp_path):
    import sys
    sys.path.insert(0, os.path.join(SRC, "tools"))
    from option_rows import one, option_defaults, select
    (tmp_path / "s.yaml").write_text(
        "name: sel\ntrials: 2\noverrides: {trajectory.frames: 3, scene.points_per_pair: 200}\n"
        "axes:\n  - key: outliers.rate\n    values: [0.1, 0.3]\nconfigurations:\n  list:\n"
        "    - {init: msac, iterations: 1000}\n    - {init: msac, lo: true, name: whatever}\n"
        "    - {init: msac, adaptive: true, sprt: true, refine: none}\n")
    run("sweep", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "out"))
    import csv
    rows = list(csv.DictReader(open(tmp_path / "out" / "summary.csv")))
    D = option_defaults(BIN)
    assert one(rows, D, {"outliers.rate": 0.3}, lo=True)["config"] == "whatever"  # found whatever its name
    assert one(rows, D, {"outliers.rate": 0.1})["config"] == "msac+propagated~adaptive/motion"  # iterations 1000 is the default
    assert len(select(rows, D, adaptive=True, sprt=True, refine="none")) == 2
    assert select(rows, D, sprt=True) == []  # every other option at its default: not the SPRT configuration
    with pytest.raises(ValueError, match="not options"):
        select(rows, D, thresold=2)


def test_a_configuration_name_parses_into_the_keywords_that_run_it():
    """parse_configuration is ConfigurationName's inverse (the C++ table's one parser): the keywords it gives run
    the configuration the name says, the same estimate as the keywords written out, and a sweep of it writes the
    same name back."""
    assert noisevo.parse_configuration("lo-msac(T=2.5)+propagated~adaptive/ba+viso2") == {
        "lo": True, "init": "msac", "threshold": 2.5, "adaptive": True, "refine": "ba", "weights": "viso2"}
    # Without +propagated the name is the paper's isotropic model, and without ~adaptive its fixed hypotheses.
    assert noisevo.parse_configuration("msac/ba") == {"init": "msac", "residual_noise": "isotropic", "adaptive": False,
                                                      "refine": "ba"}
    assert noisevo.parse_configuration("erode/ba") == {"init": "erode", "refine": "ba"}  # nothing sampled
    p = noisevo.simulate(frame=2)
    a = noisevo.estimate(p["matches"], p["rig"], seed=3, **noisevo.parse_configuration("msac/ba+viso2"))
    b = noisevo.estimate(p["matches"], p["rig"], seed=3, init="msac", refine="ba", weights="viso2",
                         residual_noise="isotropic", adaptive=False)
    assert a["success"] and a["t"] == b["t"] and a["R"] == b["R"]
    assert a["options"]["residual_noise"] == "isotropic"
    for bad in ("msac", "msac/ba@ceres:paper", "bogus/ba", ""):
        with pytest.raises(ValueError, match="name: '%s': not a configuration name" % re.escape(bad)):
            noisevo.parse_configuration(bad)


def test_every_default_that_options_prints_is_accepted_back():
    """Infinite values round-trip: options() writes acransac_max_threshold's inf default as None (JSON's null), and
    estimate() reads None back as inf; so every printed default is accepted, with the default's answer."""
    p = noisevo.simulate(frame=2)
    base = noisevo.estimate(p["matches"], p["rig"], seed=3)
    table = noisevo.options()
    assert [o["default"] for o in table if o["name"] == "acransac_max_threshold"] == [None]
    for o in table:
        r = noisevo.estimate(p["matches"], p["rig"], seed=3, **{o["name"]: o["default"]})
        assert r["success"] and r["t"] == base["t"], o["name"]
    # None is inf for every number option: refused where inf is, naming it.
    with pytest.raises(ValueError, match="--threshold: must be in"):
        noisevo.estimate(p["matches"], p["rig"], threshold=None)


def test_a_protocol_is_a_keyword_that_sets_what_it_fixes():
    """protocol="paper" is the paper's study: the same estimate as its options written out; an option given beside it
    wins, in any order; an unknown protocol is ValueError naming it."""
    p = noisevo.simulate(frame=2)
    a = noisevo.estimate(p["matches"], p["rig"], seed=3, refine="ba", protocol="paper")
    b = noisevo.estimate(p["matches"], p["rig"], seed=3, refine="ba", residual_noise="isotropic",
                         classification="paper", adaptive=False)
    assert a["t"] == b["t"] and a["protocol"] == "paper" and "protocol" not in b
    assert a["options"]["residual_noise"] == "isotropic" and a["options"]["classification"] == "paper"
    c = noisevo.estimate(p["matches"], p["rig"], seed=3, residual_noise="propagated", protocol="paper")
    d = noisevo.estimate(p["matches"], p["rig"], seed=3, protocol="paper", residual_noise="propagated")
    assert c["options"]["residual_noise"] == d["options"]["residual_noise"] == "propagated" and c["t"] == d["t"]
    with pytest.raises(ValueError, match="--protocol: 'bogus' is not one of paper, paper_noise"):
        noisevo.estimate(p["matches"], p["rig"], protocol="bogus")
