"""noisevo.testing: test any estimator against known answers, from pytest (the C++ kit's Python side).

    import noisevo, noisevo.testing as nt
    cases = nt.cases({"noise": {"sigma_px": 0.5}}, 100)          # rows, exact truth, true motion, CRLB
    nt.assert_pose_near(R, t, cases[0], rot_deg=0.01, trans_m=0.005)
    stats = nt.evaluate(cases, my_estimator)   # my_estimator(case) -> (success, R, t, inliers or None)
    nt.assert_bias_ci_contains_zero(stats); nt.assert_efficiency_at_least(stats, 0.9); nt.assert_f1_at_least(stats, 0.95)

Case t is a sweep's trial t (pair k = 1 + t mod (frames - 1) of Monte-Carlo draw t). The statistics are derived as
the bench and the C++ kit derive them (docs/testing-your-estimator.md): the signed error in the tangent of the motion
(R_est = Exp(w) R_true, t_est = Exp(w) t_true + dt), its mean's 95% CI from the Student-t quantile (scipy), efficiency
tr(mean CRLB) / tr(covariance) for rotation and translation, F1 of the reported inliers against the truth.
"""
import math

import numpy as np
from scipy import stats as _stats

from ._noisevo import simulate


def cases(scenario=None, count=1):
    """`count` known-answer cases of a scenario (None, a YAML path or a dict), as dicts from noisevo.simulate()."""
    first = simulate(scenario, frame=1, trial=0)
    frames = first["frames"]
    out = [first]
    for t in range(1, count):
        out.append(simulate(scenario, frame=1 + t % (frames - 1), trial=t))
    return out


def _log_rotation(R):
    """The rotation vector w with Exp(w) = R."""
    c = max(-1.0, min(1.0, (np.trace(R) - 1) / 2))
    angle = math.acos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-9:
        return v / 2
    return v * angle / (2 * math.sin(angle))


def tangent_error(R, t, case):
    """(w, dt): R_est = Exp(w) R_true, t_est = Exp(w) t_true + dt."""
    R, t = np.asarray(R, float), np.asarray(t, float)
    dR = R @ case["R"].T
    return np.concatenate([_log_rotation(dR), t - dR @ case["t"]])


def pose_error(R, t, case):
    """(rotation error in degrees, translation error in m) of an estimate against a case's true motion."""
    rot = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(np.asarray(R, float) @ case["R"].T) - 1) / 2))))
    return rot, float(np.linalg.norm(np.asarray(t, float) - case["t"]))


def assert_pose_near(R, t, case, rot_deg, trans_m):
    rot, trans = pose_error(R, t, case)
    assert rot <= rot_deg and trans <= trans_m, "pose is %.3g deg and %.3g m from the truth (allowed %g deg, %g m)" % (
        rot, trans, rot_deg, trans_m)


def evaluate(case_list, estimator):
    """Runs estimator(case) -> (success, R, t, inliers or None) on every case; returns the statistics as a dict."""
    errors, crlb, rot, trans, prf = [], np.zeros((6, 6)), [], [], []
    for c in case_list:
        success, R, t, inliers = estimator(c)
        if not success:
            continue
        errors.append(tangent_error(R, t, c))
        crlb += c["crlb"]
        r, tr = pose_error(R, t, c)
        rot.append(r), trans.append(tr)
        if inliers is not None and len(inliers):
            truth = np.asarray(c["inlier"], bool)
            found = np.zeros(len(truth), bool)
            found[np.asarray(inliers, int)] = True
            tp = np.count_nonzero(found & truth)
            p, q = tp / found.sum(), tp / max(1, truth.sum())
            prf.append((p, q, 2 * p * q / (p + q) if p + q else 0.0))
    n = len(errors)
    s = {"trials": len(case_list), "successes": n}
    if n == 0:
        return s
    E = np.array(errors)
    cov = np.cov(E.T, ddof=1) if n > 1 else np.zeros((6, 6))
    q = _stats.t.ppf(0.975, n - 1) if n > 1 else math.inf
    mean_crlb = crlb / n
    s.update(bias=E.mean(axis=0), bias_ci95=q * np.sqrt(np.diag(cov) / n),
             efficiency_rot=np.trace(mean_crlb[:3, :3]) / np.trace(cov[:3, :3]) if n > 1 else 0.0,
             efficiency_trans=np.trace(mean_crlb[3:, 3:]) / np.trace(cov[3:, 3:]) if n > 1 else 0.0,
             rot_err_deg_mean=float(np.mean(rot)), trans_err_m_mean=float(np.mean(trans)))
    if prf:
        s["precision"], s["recall"], s["f1"] = (float(x) for x in np.mean(prf, axis=0))
    return s


def describe(s):
    if not s.get("successes"):
        return "%d/%d succeeded" % (s.get("successes", 0), s.get("trials", 0))
    return "%d/%d succeeded; mean error %.4g deg, %.4g m; bias %s +- %s; efficiency rot %.3f trans %.3f; F1 %s" % (
        s["successes"], s["trials"], s["rot_err_deg_mean"], s["trans_err_m_mean"], np.array2string(s["bias"], precision=3),
        np.array2string(s["bias_ci95"], precision=3), s["efficiency_rot"], s["efficiency_trans"],
        "%.3f" % s["f1"] if "f1" in s else "n/a")


def assert_bias_ci_contains_zero(s):
    """Every component's CI contains 0, each at 1 - 0.05/6 (Bonferroni: all six pass together at >= 95%)."""
    assert s.get("successes", 0) >= 2, "fewer than 2 successful trials: " + describe(s)
    n = s["successes"]
    widen = _stats.t.ppf(1 - 0.025 / 6, n - 1) / _stats.t.ppf(0.975, n - 1)
    bad = [i for i in range(6) if abs(s["bias"][i]) > widen * s["bias_ci95"][i]]
    assert not bad, "signed error components %s have a mean outside their CI at 1 - 0.05/6: %s" % (bad, describe(s))


def assert_efficiency_at_least(s, minimum):
    assert s.get("successes", 0) >= 2 and s["efficiency_rot"] >= minimum and s["efficiency_trans"] >= minimum, \
        "efficiency below %g: %s" % (minimum, describe(s))


def assert_f1_at_least(s, minimum):
    assert s.get("f1", 0.0) >= minimum, "F1 below %g: %s" % (minimum, describe(s))
