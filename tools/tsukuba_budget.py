#!/usr/bin/env python3
"""New Tsukuba's step shortfall, stage by stage, each stage against a reference that does not use the stage.

    python3 tools/tsukuba_budget.py --noisevo build/release/tools/noisevo --tsukuba ../shared/data/tsukuba \
        --out results/tsukuba_budget

Prints (and writes budget.md in --out) the table of docs/real-data.md#new-tsukuba:
  1. the front end's disparity per match against the exact maps (daylight frames 1-5 are the demo's frames 1-5),
     and against the images' own patch disparity at the same points;
  2. its temporal matches against the prediction of the track and each match's own disparity (frames 201-205),
     for matches near a depth discontinuity and away from one (the discontinuities from a dense SGBM map of the
     same images);
  3. MSAC + BA on those matches against the track: every match, the smooth ones only, and the front end's own
     photometric test (--min-stereo-ncc 0.9), against a dense 6-DOF photometric alignment (no features at all).
Steps are compared as noisevo's vo writes them; the track is read as the left camera's centre
(tests/tsukuba_convention_test.cc decides it), as `noisevo matches` writes it in poses.txt. Each pair's length ratio and direction error are printed; the
summary is their median and range over the 4 pairs.
"""
import argparse
import os
import subprocess
import sys

import numpy as np

try:
    import cv2
    from scipy.optimize import least_squares
    from scipy.spatial.transform import Rotation
except ImportError as e:  # python3-opencv and python3-scipy are in scripts/setup.sh
    sys.exit("tsukuba_budget.py: %s" % e)

F, CX, CY, B = 615.0, 320.0, 240.0, 0.10
DENSE = ["--akaze-threshold", "0.0001", "--bucket-size", "0"]


def read_poses(path):
    return [np.vstack([np.array(l.split(), float).reshape(3, 4), [0, 0, 0, 1]]) for l in open(path) if l.strip()]


def read_matches(folder, k):
    return np.loadtxt(os.path.join(folder, "matches", "%06d.csv" % k), delimiter=",", skiprows=1, ndmin=2)


def step_errors(truth, estimate):
    """Per pair: |t_est| / |t_true| and the angle between them (deg)."""
    out = []
    for k in range(1, len(estimate)):
        g = (np.linalg.inv(truth[k]) @ truth[k - 1])[:3, 3]
        e = (np.linalg.inv(estimate[k]) @ estimate[k - 1])[:3, 3]
        cosine = np.clip(g @ e / np.linalg.norm(g) / np.linalg.norm(e), -1, 1)
        out.append((np.linalg.norm(e) / np.linalg.norm(g), np.degrees(np.arccos(cosine))))
    return np.array(out)


def images(root, frame):
    d = os.path.join(root, "illumination", "daylight")
    left = cv2.imread(os.path.join(d, "left", "tsukuba_daylight_L_%05d.png" % frame), cv2.IMREAD_GRAYSCALE)
    right = cv2.imread(os.path.join(d, "right", "tsukuba_daylight_R_%05d.png" % frame), cv2.IMREAD_GRAYSCALE)
    if left is None or right is None:
        sys.exit("tsukuba_budget.py: %s: frame %d is missing" % (d, frame))
    return left, right


def sgbm(left, right):
    """A dense disparity (1/16 px) and its local range over 9 x 9 (a depth discontinuity where it exceeds 1)."""
    matcher = cv2.StereoSGBM_create(minDisparity=0, numDisparities=96, blockSize=5, P1=200, P2=800,
                                    uniquenessRatio=10, mode=cv2.STEREO_SGBM_MODE_HH)
    d = matcher.compute(left, right).astype(np.float32) / 16
    window = np.ones((9, 9), np.uint8)
    return d, cv2.dilate(d, window) - cv2.erode(d, window)


def at(image, u, v):
    return image[np.clip(np.round(v).astype(int), 0, image.shape[0] - 1),
                 np.clip(np.round(u).astype(int), 0, image.shape[1] - 1)]


def patch_disparity(left, right, u, v, start, half=5, reach=1.0, step=0.02):
    """The images' own disparity at (u, v): the shift within start +- reach (on a `step` grid) at which the right
    image's (2 half + 1)^2 patch best correlates with the left one, both sampled bilinearly. NaN where the best
    correlation is below 0.9 or the best shift is at the grid's end."""
    offsets = np.arange(-half, half + 1, dtype=np.float32)
    dy, dx = np.meshgrid(offsets, offsets, indexing="ij")
    n = len(u)

    def patches(image, x, y):
        mx = (x[:, None, None] + dx[None]).astype(np.float32).reshape(n * len(offsets), -1)
        my = (y[:, None, None] + dy[None]).astype(np.float32).reshape(n * len(offsets), -1)
        p = cv2.remap(image.astype(np.float32), mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        p = p.reshape(n, -1)
        p = p - p.mean(axis=1, keepdims=True)
        return p / (np.linalg.norm(p, axis=1, keepdims=True) + 1e-9)

    a = patches(left, u, v)
    shifts = np.arange(-reach, reach + step / 2, step)
    scores = np.stack([(a * patches(right, u - start - s, v)).sum(axis=1) for s in shifts])
    best = scores.argmax(axis=0)
    disparity = start + shifts[best]
    bad = (scores.max(axis=0) < 0.9) | (best == 0) | (best == len(shifts) - 1)
    disparity[bad] = np.nan
    return disparity


def run(cmd):
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit("tsukuba_budget.py: %s failed: %s" % (" ".join(cmd), result.stderr.strip()))
    return result.stdout


def matches_folder(noisevo, root, out, name, flags):
    folder = os.path.join(out, name)
    run([noisevo, "matches", "--tsukuba", root, "--illumination", "daylight", "--out", folder] + flags)
    return folder


def vo(noisevo, folder, out_name):
    path = folder + "_" + out_name + ".txt"
    run([noisevo, "vo", "--sequence", folder, "--init", "msac", "--refine", "ba", "--out", path])
    return read_poses(path)


def subset_folder(src, dst, keep_of_pair):
    """A copy of a matches folder with only the rows keep_of_pair(k, rows) keeps."""
    os.makedirs(os.path.join(dst, "matches"), exist_ok=True)
    for name in ("calib.txt", "poses.txt", "scenario.yaml"):
        with open(os.path.join(src, name)) as a, open(os.path.join(dst, name), "w") as b:
            b.write(a.read())
    k = 1
    while os.path.exists(os.path.join(src, "matches", "%06d.csv" % k)):
        header = open(os.path.join(src, "matches", "%06d.csv" % k)).readline()
        rows = read_matches(src, k)
        keep = keep_of_pair(k, rows)
        with open(os.path.join(dst, "matches", "%06d.csv" % k), "w") as f:
            f.write(header)
            for r in rows[keep]:
                f.write("%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%d\n" % (r[0], *r[1:7], r[7], r[8]))
        k += 1
    return dst


def dense_alignment(root, first, truth):
    """6-DOF photometric alignment of left frame `first` to each later one, depth from SGBM (away from
    discontinuities), started at the truth: the images' own motion, with no feature."""
    left, right = images(root, first)
    d, spread = sgbm(left, right)
    image = left.astype(np.float32)
    gx = cv2.Sobel(image, cv2.CV_32F, 1, 0)
    gy = cv2.Sobel(image, cv2.CV_32F, 0, 1)
    ok = (d > 5) & (np.hypot(gx, gy) > 20) & (spread < 1.0)
    ok[:10] = ok[-10:] = False
    ok[:, :10] = ok[:, -10:] = False
    v, u = np.nonzero(ok)
    z = F * B / d[ok]
    points = np.stack([(u - CX) * z / F, (v - CY) * z / F, z])
    reference = image[ok]
    out = []
    for k in range(1, 5):
        target = images(root, first + k)[0].astype(np.float32)
        g = np.linalg.inv(truth[k]) @ truth[0]

        def residual(x):
            q = Rotation.from_rotvec(x[:3]).as_matrix() @ g[:3, :3] @ points + (g[:3, 3] + x[3:])[:, None]
            pu = (F * q[0] / q[2] + CX).astype(np.float32)
            pv = (F * q[1] / q[2] + CY).astype(np.float32)
            n = len(pu)
            m = (n + 255) // 256 * 256  # remap's maps are at most 32767 wide
            sampled = cv2.remap(target, np.pad(pu, (0, m - n)).reshape(-1, 256),
                                np.pad(pv, (0, m - n)).reshape(-1, 256), cv2.INTER_LINEAR,
                                borderMode=cv2.BORDER_CONSTANT, borderValue=-1000).ravel()[:n]
            r = sampled - reference
            r[sampled < -500] = 0
            return np.clip(r, -20, 20)

        x = least_squares(residual, np.zeros(6), loss="huber", f_scale=5, x_scale=1e-3, diff_step=1e-3).x
        t = g[:3, 3] + x[3:]
        cosine = np.clip(t @ g[:3, 3] / np.linalg.norm(t) / np.linalg.norm(g[:3, 3]), -1, 1)
        out.append((np.linalg.norm(t) / np.linalg.norm(g[:3, 3]), np.degrees(np.arccos(cosine))))
    return np.array(out)  # frame first -> first + k, k = 1..4


def summary(e):
    return "%.3f (%.3f-%.3f) | %.2f (%.2f-%.2f)" % (np.median(e[:, 0]), e[:, 0].min(), e[:, 0].max(),
                                                     np.median(e[:, 1]), e[:, 1].min(), e[:, 1].max())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--noisevo", required=True)
    ap.add_argument("--tsukuba", required=True, help="the folder holding stereo_00001-00005, stereo_00201-00205, demo200")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    start = os.path.join(a.tsukuba, "stereo_00001-00005", "NewTsukubaStereoDataset")
    late = os.path.join(a.tsukuba, "stereo_00201-00205", "NewTsukubaStereoDataset")
    maps = os.path.join(a.tsukuba, "demo200", "groundtruth", "disparity_maps", "left")
    lines = []

    def say(text=""):
        print(text)
        lines.append(text)

    # 1. Disparity per match against the exact maps (stored as the floor: + 0.5 is the unbiased reading).
    say("## 1. Disparity: the front end's uL - uR against the exact map + 0.5 (frames 1-5; the images' own")
    say("##    disparity is map + 0.70 px, tests/tsukuba_convention_test.cc: 0.20 px beyond it is the images' f B)")
    for label, flags in (("every match", DENSE), ("--min-stereo-ncc 0.9", DENSE + ["--min-stereo-ncc", "0.9"])):
        early = matches_folder(a.noisevo, start, a.out, "frames_1-5" + ("_ncc" if len(flags) > 4 else ""), flags)
        excess, against_images, spread_images = [], [], []
        for k in range(1, 5):
            rows = read_matches(early, k)
            exact_map = cv2.imread(os.path.join(maps, "frame_%d.png" % k), cv2.IMREAD_UNCHANGED).astype(np.float32)
            window = np.ones((9, 9), np.uint8)
            jump = at(cv2.dilate(exact_map, window) - cv2.erode(exact_map, window), rows[:, 1], rows[:, 3]) > 1
            e = rows[:, 1] - rows[:, 2] - (at(exact_map, rows[:, 1], rows[:, 3]) + 0.5)
            inside = np.abs(e) < 3
            excess.append((np.median(e[inside]), np.mean(e[inside]), np.median((rows[:, 1] - rows[:, 2])[inside]),
                           np.median(e[inside & ~jump]), np.median(e[inside & jump]), np.mean(jump[inside])))
            left, right = images(start, k)
            own = patch_disparity(left, right, rows[:, 1], rows[:, 3], rows[:, 1] - rows[:, 2])
            against_images.append(np.nanmedian(rows[:, 1] - rows[:, 2] - own))
            spread_images.append(np.nanstd(rows[:, 1] - rows[:, 2] - own))
        excess = np.array(excess)
        say("%-22s the front end's uL - uR against the images' own disparity at the same points (11 x 11 patches, "
            "0.02 px grid): median %+.3f px (pairs %+.3f..%+.3f), sd %.2f" % (
                label, np.median(against_images), min(against_images), max(against_images), np.mean(spread_images)))
        say("%-22s median excess %.2f px (pairs %.2f-%.2f), mean %.2f, at a median disparity of %.1f px: "
            "depth %.1f%% short" % (label, np.median(excess[:, 0]), excess[:, 0].min(), excess[:, 0].max(),
                                   np.mean(excess[:, 1]), np.median(excess[:, 2]),
                                   100 * np.median(excess[:, 0] / excess[:, 2])))
        say("%-22s of which: %.2f px where the map is smooth over 9 x 9, %.2f px within 4 px of a jump (%.0f%% of "
            "the rows)" % (label, np.median(excess[:, 3]), np.median(excess[:, 4]), 100 * np.mean(excess[:, 5])))

    # 2. Temporal matches against the track's prediction from each match's own disparity (frames 201-205).
    every = matches_folder(a.noisevo, late, a.out, "frames_201-205", DENSE)
    # The track as noisevo's reader gives it (the left camera, KITTI axes, frame 201 the identity): not read again here.
    truth = read_poses(os.path.join(every, "poses.txt"))
    checked = matches_folder(a.noisevo, late, a.out, "frames_201-205_ncc", DENSE + ["--min-stereo-ncc", "0.9"])
    spread = {k: sgbm(*images(late, 201 + k))[1] for k in range(0, 5)}

    def near_edge(k, rows):
        return np.maximum(at(spread[k - 1], rows[:, 1], rows[:, 3]), at(spread[k], rows[:, 4], rows[:, 6])) > 1.0

    say()
    say("## 2. Temporal matches: measured uL - predicted (track + own disparity), px, frames 201-205")
    for label, select in (("away from a discontinuity", False), ("within 4 px of one", True)):
        r = []
        for k in range(1, 5):
            rows = read_matches(every, k)
            rows = rows[near_edge(k, rows) == select]
            g = np.linalg.inv(truth[k]) @ truth[k - 1]
            d = rows[:, 1] - rows[:, 2]
            z = F * B / d
            p = np.stack([(rows[:, 1] - CX) * z / F, (rows[:, 3] - CY) * z / F, z])
            q = g[:3, :3] @ p + g[:3, 3:4]
            e = rows[:, 4] - (F * q[0] / q[2] + CX)
            r.append((np.median(e[np.abs(e) < 2]), np.mean(e[np.abs(e) < 2]), np.std(e[np.abs(e) < 2]), len(rows)))
        r = np.array(r)
        say("%s: median %.3f px (pairs %.3f..%.3f), mean %.3f, sd %.2f, %d rows a pair" % (
            label, np.median(r[:, 0]), r[:, 0].min(), r[:, 0].max(), np.mean(r[:, 1]), np.mean(r[:, 2]),
            np.median(r[:, 3])))

    # 3. The estimate's steps: length ratio | direction (deg), median (range) over the 4 pairs.
    say()
    say("## 3. MSAC + BA steps against the track, frames 201-205: length ratio | direction error (deg)")
    smooth = subset_folder(every, os.path.join(a.out, "frames_201-205_smooth"), lambda k, r: ~near_edge(k, r))
    edges = subset_folder(every, os.path.join(a.out, "frames_201-205_edges"), lambda k, r: near_edge(k, r))
    for label, folder in (("every match", every), ("near discontinuities only", edges),
                          ("away from discontinuities (SGBM mask)", smooth),
                          ("--min-stereo-ncc 0.9 (the front end's own test)", checked)):
        say("%-48s %s" % (label, summary(step_errors(truth, vo(a.noisevo, folder, "ba")))))
    say("%-48s %s" % ("dense photometric 6-DOF, frame 201 -> 202..205", summary(dense_alignment(late, 201, truth))))
    with open(os.path.join(a.out, "budget.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
