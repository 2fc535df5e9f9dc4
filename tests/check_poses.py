#!/usr/bin/env python3
"""Accuracy checks of noisevo's outputs against a poses file, knowing only CONVENTIONS.md.

  check_poses.py estimate GT_POSES K ESTIMATE.json TRANS_M ROT_DEG
      the JSON of `noisevo estimate` on pair K (frames K-1 -> K) against X_K = T_K^-1 T_{K-1}; with a reported
      motion_covariance the translation must also lie within 5 sigma of it (sigma^2 = its largest
      translation eigenvalue, per axis: a bound derived from the noise, not a fixed number)
  check_poses.py vo GT_POSES EST_POSES TRANS_M ROT_DEG
      every frame-to-frame motion of an estimated poses file against the ground truth's, and the estimate is not
      the identity where the truth moves (a VO writing identity poses fails)
Exits 0 when every bound holds, 1 naming the first that does not.
"""
import json
import math
import sys

import numpy as np


def read_poses(path):
    poses = []
    for line in open(path):
        if not line.strip() or line.startswith("#"):
            continue
        v = [float(x) for x in line.split()]
        assert len(v) == 12, f"{path}: a pose line has {len(v)} numbers"
        T = np.eye(4)
        T[:3, :] = np.array(v).reshape(3, 4)
        poses.append(T)
    return poses


def curr_from_prev(poses, k):
    return np.linalg.inv(poses[k]) @ poses[k - 1]


def angle_deg(R):
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(R) - 1) / 2))))


def errors(est, truth):
    return np.linalg.norm(est[:3, 3] - truth[:3, 3]), angle_deg(est[:3, :3] @ truth[:3, :3].T)


def check_estimate(gt_path, k, json_path, trans_m, rot_deg):
    d = json.load(open(json_path))
    assert d["success"], d.get("failure")
    est = np.eye(4)
    est[:3, :3] = np.array(d["R"])
    est[:3, 3] = np.array(d["t"])
    truth = curr_from_prev(read_poses(gt_path), k)
    dt, dr = errors(est, truth)
    assert dt < trans_m and dr < rot_deg, f"pair {k}: {dt:.4f} m, {dr:.4f} deg (bounds {trans_m} m, {rot_deg} deg)"
    cov = d.get("refinement", {}).get("motion_covariance")
    if cov is not None:
        sigma = math.sqrt(max(np.linalg.eigvalsh(np.array(cov)[3:, 3:])))
        e = est[:3, 3] - truth[:3, 3]
        assert np.all(np.abs(e) < 5 * sigma), f"pair {k}: error {e} outside 5 sigma = {5 * sigma:.4f} m"
    print(f"estimate pair {k}: {dt * 1e3:.2f} mm, {dr:.4f} deg")


def check_vo(gt_path, est_path, trans_m, rot_deg):
    gt, est = read_poses(gt_path), read_poses(est_path)
    assert len(gt) == len(est), f"{len(est)} estimated poses, {len(gt)} in the ground truth"
    worst_t = worst_r = 0.0
    for k in range(1, len(gt)):
        truth, x = curr_from_prev(gt, k), curr_from_prev(est, k)
        dt, dr = errors(x, truth)
        assert dt < trans_m and dr < rot_deg, f"pair {k}: {dt:.4f} m, {dr:.4f} deg (bounds {trans_m} m, {rot_deg} deg)"
        moved = np.linalg.norm(truth[:3, 3])
        if moved > 10 * trans_m:
            assert np.linalg.norm(x[:3, 3]) > 0.5 * moved, f"pair {k}: the estimate barely moves"
        worst_t, worst_r = max(worst_t, dt), max(worst_r, dr)
    print(f"vo: {len(gt) - 1} pairs, worst {worst_t * 1e3:.2f} mm and {worst_r:.4f} deg")


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "estimate":
        check_estimate(sys.argv[2], int(sys.argv[3]), sys.argv[4], float(sys.argv[5]), float(sys.argv[6]))
    elif mode == "vo":
        check_vo(sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]))
    else:
        sys.exit("usage: check_poses.py estimate|vo ...")
