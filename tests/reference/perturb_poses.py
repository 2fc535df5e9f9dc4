"""Perturb a KITTI poses file with a known, seeded per-pair error (issue 36's known answer for the ground truth's
own error): each relative motion X_k = T_k^-1 T_(k-1) (curr_from_prev) becomes R' = Exp(w) R, t' = Exp(w) t + dt
with w ~ N(0, rot_sd^2 I) and dt ~ N(0, trans_sd^2 I) per axis (eval::PerturbMotion's model), and the poses are
chained again from the first.  usage: perturb_poses.py IN OUT TRANS_SD_M ROT_SD_DEG SEED"""
import sys

import numpy as np
from scipy.spatial.transform import Rotation


def read(path):
    T = []
    for line in open(path):
        v = [float(x) for x in line.split()]
        if len(v) != 12:
            raise ValueError("%s: a line of %d numbers (KITTI poses have 12)" % (path, len(v)))
        m = np.eye(4)
        m[:3, :] = np.array(v).reshape(3, 4)
        T.append(m)
    return T


def main():
    src, dst, trans_sd, rot_sd_deg, seed = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
    T = read(src)
    rng = np.random.default_rng(seed)
    out = [T[0]]
    for k in range(1, len(T)):
        X = np.linalg.inv(T[k]) @ T[k - 1]
        dR = Rotation.from_rotvec(np.radians(rot_sd_deg) * rng.standard_normal(3)).as_matrix()
        Xp = np.eye(4)
        Xp[:3, :3] = dR @ X[:3, :3]
        Xp[:3, 3] = dR @ X[:3, 3] + trans_sd * rng.standard_normal(3)
        out.append(out[-1] @ np.linalg.inv(Xp))
    with open(dst, "w") as f:
        for m in out:
            f.write(" ".join("%.12e" % x for x in m[:3, :].ravel()) + "\n")


if __name__ == "__main__":
    main()
