"""A property over every numeric option of `noisevo estimate` and the Python keywords (issue 28): for each value
class (default, boundary, just outside, NaN, +-inf, huge, tiny, wrong type) the answer is either correct or an error
naming the option: exit 2 with one stderr line holding the option's name, or ValueError/TypeError naming it. Never a
success with a wrong motion, never exit 1 or a crash.

The numeric options are read from `noisevo estimate --help` (CLI11 prints each option's type), so an option added
later is covered without a change here; each runs with an initialiser it applies to."""
import json
import math
import os
import re
import subprocess

import numpy as np
import pytest

import noisevo
from applicability import as_flags, needs_a_sequence, where_it_applies

BIN = os.environ.get("NOISEVO_BIN", "noisevo")
TABLE = {o["flag"]: o for o in json.loads(subprocess.run([BIN, "options", "--json"], capture_output=True, text=True,
                                                          check=True).stdout)}


def command(flag, calib, matches):
    """The command that reads an option: estimate on the pair, or vo on its sequence for a window's option."""
    if flag in TABLE and needs_a_sequence(TABLE[flag]):
        folder = os.path.dirname(calib)
        return [BIN, "vo", "--sequence", folder, "--out", os.path.join(folder, "vo_poses.txt")]
    return [BIN, "estimate", "--calib", str(calib), "--matches", str(matches)]


def applies(flag):
    """The flags under which an option is read (its applicability in the table); MSAC and motion otherwise."""
    return as_flags({k: v for k, v in where_it_applies(TABLE[flag]).items() if "--" + k != flag}) if flag in TABLE else []
VALUES = ["0", "-1", "1e-300", "0.5", "1", "2", "8", "30", "31", "100", "101", "1e6", "1e308", "nan", "inf", "-inf",
          "abc", "1e3", "2147483648", "1.5"]
# A correct answer on the test pair (sigma = 0.5 px, 30% outliers, 1000 rows): within 5 cm and 0.5 deg of the truth
# for a raw initialiser (measured 1-20 mm), whatever value it was given.
TRANS_M, ROT_DEG = 0.05, 0.5


def numeric_options():
    text = subprocess.run([BIN, "estimate", "--help"], capture_output=True, text=True, check=True).stdout
    return sorted(set(re.findall(r"^\s+(--[a-z-]+) (?:FLOAT|INT|UINT)", text, re.M)))


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    d = tmp_path_factory.mktemp("pair")
    scenario = d / "s.yaml"
    scenario.write_text(json.dumps({"trajectory": {"frames": 3}, "seed": 4}))
    subprocess.run([BIN, "simulate", str(scenario), "--out", str(d / "seq")], check=True, capture_output=True)
    poses = [np.array([float(x) for x in l.split()]).reshape(3, 4) for l in open(d / "seq" / "poses.txt") if l.strip()]
    T = [np.vstack([p, [0, 0, 0, 1]]) for p in poses]
    truth = np.linalg.inv(T[1]) @ T[0]
    return d / "seq" / "calib.txt", d / "seq" / "matches" / "000001.csv", truth


def test_every_numeric_option_is_found():
    names = numeric_options()
    for expected in ("--threshold", "--iterations", "--seed", "--sigma-max", "--confidence", "--erode-b"):
        assert expected in names, names


def rotation_deg(R):
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2))))


@pytest.mark.parametrize("option", numeric_options())
def test_a_cli_value_is_answered_correctly_or_refused_naming_the_option(pair, option):
    calib, matches, truth = pair
    for value in VALUES:
        args = command(option, calib, matches)
        if option not in ("--iterations", "--erode-max-iterations"):  # ERODE's cap: one of the two, not both
            args += ["--iterations", "300"]
        args += applies(option) + [option + "=" + value]
        r = subprocess.run(args, capture_output=True, text=True, timeout=120)
        where = "%s=%s: exit %d, stderr %r" % (option, value, r.returncode, r.stderr[:300])
        assert r.returncode in (0, 2), where
        if r.returncode == 2:
            lines = r.stderr.strip().split("\n")
            assert len(lines) == 1 and option.lstrip("-").split("-")[0] in lines[0].replace("_", "-"), where
            continue
        if args[1] == "vo":  # the sequence's first pair, from the poses it wrote
            T = [np.vstack([np.array([float(x) for x in l.split()]).reshape(3, 4), [0, 0, 0, 1]])
                 for l in open(args[5]) if l.strip()]
            d = {"success": True, "R": (np.linalg.inv(T[1]) @ T[0])[:3, :3], "t": (np.linalg.inv(T[1]) @ T[0])[:3, 3]}
        else:
            d = json.loads(r.stdout)
        if not d["success"]:
            assert d["failure"], where
            continue
        if option == "--iterations" and float(value) < 100:
            continue  # a budget of a few samples is the user's choice: its estimate may be poor, not wrong
        R, t = np.array(d["R"]), np.array(d["t"])
        err_t = np.linalg.norm(t - truth[:3, 3])
        err_r = rotation_deg(R @ truth[:3, :3].T)
        assert err_t < TRANS_M and err_r < ROT_DEG, "%s: a success %.3f m, %.3f deg off the truth" % (where, err_t, err_r)


KEYWORDS = {"threshold": "threshold", "iterations": "iterations", "seed": "seed", "sigma": "sigma",
            "min_depth": "min_depth", "confidence": "confidence", "sigma_max": "sigma_max", "erode_b": "erode_b",
            "noise_dof": "noise_dof", "acransac_max_threshold": "acransac_max_threshold"}
PY_VALUES = [0, -1, 1e-300, 0.5, 2, 31, 101, 1e6, 1e308, float("nan"), float("inf"), -float("inf"), "abc", True,
             None, [1], 2**31, 2**64, 1.5, np.float64(2.0), np.int64(300)]


@pytest.mark.parametrize("keyword", sorted(KEYWORDS))
def test_a_python_value_is_answered_correctly_or_refused_naming_the_keyword(keyword):
    p = noisevo.simulate({"trajectory": {"frames": 3}, "seed": 4}, frame=1)
    for value in PY_VALUES:
        flag = "--" + keyword.replace("_", "-")
        kw = {"init": "msac", "iterations": 300, **(where_it_applies(TABLE[flag]) if flag in TABLE else {}),
              keyword: value}
        where = "%s=%r" % (keyword, value)
        try:
            d = noisevo.estimate(p["matches"], p["rig"], **kw)
        except (ValueError, TypeError) as e:
            assert keyword.split("_")[0] in str(e).replace("-", "_"), "%s: %s" % (where, e)
            continue
        if not d["success"]:
            assert d["failure"], where
            continue
        if keyword == "iterations" and isinstance(value, (int, np.integer)) and value < 100:
            continue  # a budget of a few samples is the user's choice: its estimate may be poor, not wrong
        err_t = np.linalg.norm(np.array(d["t"]) - p["t"])
        err_r = rotation_deg(np.array(d["R"]) @ p["R"].T)
        assert err_t < TRANS_M and err_r < ROT_DEG, "%s: a success %.3f m, %.3f deg off" % (where, err_t, err_r)


def ranged_options():
    table = json.loads(subprocess.run([BIN, "options", "--json"], capture_output=True, text=True, check=True).stdout)
    return [(o["flag"], o["type"], o["range"]) for o in table if "range" in o]


@pytest.mark.parametrize("flag,kind,rng", ranged_options(), ids=lambda v: v if isinstance(v, str) else "")
def test_each_range_of_the_table_is_the_one_the_command_line_keeps(pair, flag, kind, rng):
    """The table's range (`noisevo options --json`, the constant Check() tests): each closed end and the middle are
    accepted (exit 0), each open end and a step past each end refused with exit 2 and the range's own text."""
    calib, matches, _ = pair
    lo, hi = rng["lo"], rng["hi"] if rng["hi"] is not None else math.inf
    step = 1 if kind == "int" else max(1e-9, 1e-6 * (hi - lo if math.isfinite(hi) else 1))
    cases = [(lo, not rng["lo_open"]), (lo - step, False)]
    if math.isfinite(hi):
        cases += [(hi, not rng["hi_open"]), (hi + step, False), ((lo + hi) / 2, True)]
    for value, accepted in cases:
        if kind == "int":
            if value != int(value):
                continue
            value = int(value)
            if accepted and value > 1000:
                continue  # a million hypotheses or iterations: accepted by the same Check, too slow to run here
        args = command(flag, calib, matches) + ["--iterations", "100"]
        if flag in ("--iterations", "--erode-max-iterations"):  # ERODE's cap: one of the two, not both
            args = args[:-2]
        args += applies(flag) + [flag + "=" + repr(value)]
        r = subprocess.run(args, capture_output=True, text=True, timeout=120)
        where = "%s=%r: exit %d, %s" % (flag, value, r.returncode, r.stderr.strip())
        if accepted:
            assert r.returncode == 0, where
        else:
            assert r.returncode == 2 and (flag + ": must be in " + rng["text"].split(" (")[0]) in r.stderr, where
