#!/usr/bin/env python3
"""An outside check of a sequence folder, written from ../shared/CONVENTIONS.md alone (no noisevo code).

usage: check_sequence.py DIR [--exact]
Checks calib.txt (P0/P1, 12 numbers, positive baseline), poses.txt (12 numbers a line, T_0 = identity, rotations),
matches/NNNNNN.csv for pairs 1..n-1 (header with the required columns, inlier 0/1, positive disparity), scenario.yaml
present. With --exact (zero noise, no bias) every inlier row must reproject under X_k = T_k^-1 T_{k-1} to 1e-6 px.
Exit 0 when all holds, 1 with a message otherwise.
"""
import csv
import math
import os
import sys


def fail(msg):
    print("check_sequence: " + msg)
    sys.exit(1)


def read_calib(path):
    rows = {}
    for line in open(path):
        if ":" not in line:
            continue
        key, rest = line.split(":", 1)
        if key.strip() in ("P0", "P1"):
            vals = [float(x) for x in rest.split()]
            if len(vals) != 12:
                fail(f"{path}: {key} has {len(vals)} numbers")
            rows[key.strip()] = vals
    if "P0" not in rows or "P1" not in rows:
        fail(f"{path}: P0 or P1 missing")
    f, cx, cy = rows["P0"][0], rows["P0"][2], rows["P0"][6]
    b = -rows["P1"][3] / rows["P1"][0]
    if not (f > 0 and b > 0):
        fail(f"{path}: f = {f}, B = {b}")
    return f, cx, cy, b


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))] for i in range(len(a))]


def read_poses(path):
    poses = []
    for n, line in enumerate(open(path), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        v = [float(x) for x in line.split()]
        if len(v) != 12:
            fail(f"{path}:{n}: {len(v)} numbers")
        T = [v[0:4], v[4:8], v[8:12], [0, 0, 0, 1]]
        R = [row[:3] for row in T[:3]]
        RtR = mat_mul([list(r) for r in zip(*R)], R)
        if max(abs(RtR[i][j] - (i == j)) for i in range(3) for j in range(3)) > 1e-6:
            fail(f"{path}:{n}: not a rotation")
        poses.append(T)
    return poses


def inverse(T):
    R = [row[:3] for row in T[:3]]
    Rt = [list(r) for r in zip(*R)]
    t = [T[i][3] for i in range(3)]
    ti = [-sum(Rt[i][k] * t[k] for k in range(3)) for i in range(3)]
    return [Rt[0] + [ti[0]], Rt[1] + [ti[1]], Rt[2] + [ti[2]], [0, 0, 0, 1]]


def main():
    if len(sys.argv) < 2:
        fail("usage: check_sequence.py DIR [--exact]")
    d, exact = sys.argv[1], "--exact" in sys.argv
    f, cx, cy, B = read_calib(os.path.join(d, "calib.txt"))
    poses = read_poses(os.path.join(d, "poses.txt"))
    if not os.path.exists(os.path.join(d, "scenario.yaml")):
        fail("scenario.yaml missing")
    if len(poses) < 2:
        fail("fewer than 2 poses")
    # (poses.txt is the truth; a real-data folder without one is checked by its matches alone.)
    if max(abs(poses[0][i][j] - (i == j)) for i in range(3) for j in range(4)) > 1e-9:
        fail("T_0 is not the identity")
    worst = 0.0
    rows_total = 0
    for k in range(1, len(poses)):
        path = os.path.join(d, "matches", f"{k:06d}.csv")
        if not os.path.exists(path):
            fail(f"{path} missing")
        X = mat_mul(inverse(poses[k]), poses[k - 1])  # curr_from_prev
        with open(path) as fh:
            reader = csv.DictReader(line for line in fh if not line.startswith("#"))
            for col in ("ul_prev", "ur_prev", "v_prev", "ul", "ur", "v"):
                if col not in reader.fieldnames:
                    fail(f"{path}: no column {col}")
            for row in reader:
                rows_total += 1
                z = [float(row[c]) for c in ("ul_prev", "ur_prev", "v_prev", "ul", "ur", "v")]
                if not all(math.isfinite(x) for x in z) or z[0] - z[1] <= 0 or z[3] - z[4] <= 0:
                    fail(f"{path}: bad row {row}")
                if "inlier" in row and row["inlier"] not in ("0", "1"):
                    fail(f"{path}: inlier column must be 0/1")
                if exact and row.get("inlier", "1") == "1":
                    Z = f * B / (z[0] - z[1])
                    Y = [(z[0] - cx) * Z / f, (z[2] - cy) * Z / f, Z]
                    Yc = [sum(X[i][j] * Y[j] for j in range(3)) + X[i][3] for i in range(3)]
                    p = [f * Yc[0] / Yc[2] + cx, f * (Yc[0] - B) / Yc[2] + cx, f * Yc[1] / Yc[2] + cy]
                    worst = max(worst, max(abs(p[i] - z[3 + i]) for i in range(3)))
    if exact and worst > 1e-6:
        fail(f"inlier rows do not reproject under the poses: worst {worst:.3g} px")
    print(f"check_sequence: {d}: {len(poses)} frames, {rows_total} rows, conventions hold"
          + (f", worst reprojection {worst:.2e} px" if exact else ""))


if __name__ == "__main__":
    main()
