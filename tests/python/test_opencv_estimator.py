"""An outside estimator tested with noisevo.testing, as a user would test their own: OpenCV's solvePnPRansac (P3P,
T = 2 px on the left image) then solvePnPRefineLM on its inliers, given the frame k-1 points triangulated from each
row and the frame-k left image points. The Python twin of tests/consumer/opencv_estimator_test.cc."""
import cv2
import numpy as np

import noisevo.testing as nt


def triangulate(rows, rig):
    """Frame k-1 points from the (uL, uR, v) of each row's previous measurement; None where the disparity is <= 0."""
    d = rows[:, 0] - rows[:, 1]
    ok = d > 1e-9
    z = rig["f"] * rig["baseline"] / np.where(ok, d, 1.0)
    pts = np.stack([(rows[:, 0] - rig["cx"]) * z / rig["f"], (rows[:, 2] - rig["cy"]) * z / rig["f"], z], axis=1)
    return pts, ok


def opencv_pnp(case):
    rig, m = case["rig"], case["matches"]
    pts, ok = triangulate(m[:, :3], rig)
    rows = np.flatnonzero(ok)
    obj = pts[rows]
    img = np.ascontiguousarray(m[rows][:, [3, 5]])  # frame-k uL, v
    K = np.array([[rig["f"], 0, rig["cx"]], [0, rig["f"], rig["cy"]], [0, 0, 1]])
    cv2.setRNGSeed(int(case["trial"]))
    found, rvec, tvec, inliers = cv2.solvePnPRansac(obj, img, K, None, iterationsCount=1000, reprojectionError=2.0,
                                                    confidence=0.999, flags=cv2.SOLVEPNP_P3P)
    if not found or inliers is None or len(inliers) < 6:
        return False, None, None, None
    inliers = inliers.ravel()
    rvec, tvec = cv2.solvePnPRefineLM(obj[inliers], img[inliers], K, None, rvec, tvec)
    return True, cv2.Rodrigues(rvec)[0], tvec.ravel(), np.sort(rows[inliers])


def kitti_like(sigma, rate):
    return {"noise": {"sigma_px": sigma}, "outliers": {"rate": rate}, "trajectory": {"frames": 21}}


def test_opencv_pnp_on_exact_data_gives_the_exact_motion():
    cv2.setNumThreads(1)
    for case in nt.cases(kitti_like(0.0, 0.3), 5):
        success, R, t, _ = opencv_pnp(case)
        assert success
        nt.assert_pose_near(R, t, case, rot_deg=1e-6, trans_m=1e-6)


def test_opencv_pnp_on_noisy_data_its_bias_efficiency_and_inliers():
    cv2.setNumThreads(1)
    s = nt.evaluate(nt.cases(kitti_like(0.5, 0.3), 100), opencv_pnp)
    print("OpenCV solvePnPRansac + LM:", nt.describe(s))
    assert s["successes"] == 100
    nt.assert_bias_ci_contains_zero(s)
    nt.assert_f1_at_least(s, 0.8)  # measured 0.90
    # Left-image reprojection of points triangulated in frame k-1 alone is far from the bound: measured 0.10 (rotation)
    # and 0.05 (translation), as the C++ twin measures; 7.5 mm mean error.
    nt.assert_efficiency_at_least(s, 0.03)
    assert s["trans_err_m_mean"] < 0.012, nt.describe(s)
