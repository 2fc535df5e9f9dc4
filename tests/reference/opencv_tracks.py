#!/usr/bin/env python3
"""A test's independent reference (tests/tracks_real_test.sh), not a tool: feature-track lengths of a real front end
written with OpenCV's Python API alone (docs/simulator.md, "Feature tracks"), against which `noisevo temporal-stats`
(the one track linker a user runs) is checked. A-KAZE with mutual brute-force Hamming matching between consecutive
images, as noisevo's front end matches left(k-1) <-> left(k), chained into tracks. Prints the mean length (frames a feature is seen in) of the tracks born and ended inside the sequence.
usage: opencv_tracks.py IMAGE_FOLDER [--max-features N] [--max-px D]"""
import argparse
import glob
import os

import cv2
import numpy as np

ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("folder")
ap.add_argument("--max-px", type=float, default=60.0, help="largest image motion of a match (px)")
a = ap.parse_args()
paths = sorted(glob.glob(os.path.join(a.folder, "*.png")))
akaze = cv2.AKAZE_create()
bf = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=True)
prev_kp, prev_desc, prev_track = None, None, None
lengths, next_id, born, alive_len = [], 0, {}, {}
for f, path in enumerate(paths):
    kp, desc = akaze.detectAndCompute(cv2.imread(path, cv2.IMREAD_GRAYSCALE), None)
    track = np.full(len(kp), -1)
    if prev_kp is not None:
        for m in bf.match(prev_desc, desc):
            if np.hypot(*np.subtract(kp[m.trainIdx].pt, prev_kp[m.queryIdx].pt)) <= a.max_px:
                track[m.trainIdx] = prev_track[m.queryIdx]
        continued = set(track[track >= 0])
        for t in set(prev_track) - continued:  # ended in frame f - 1
            if born[t] > 0:  # not cut by the start
                lengths.append(alive_len[t])
    for i in np.flatnonzero(track < 0):
        track[i] = next_id
        born[next_id], alive_len[next_id] = f, 0
        next_id += 1
    for t in track:
        alive_len[t] += 1
    prev_kp, prev_desc, prev_track = kp, desc, track
lengths = np.array(lengths)
print("%s: %d images, %d tracks ended inside; length mean %.2f, median %d, share >= 2 frames %.2f, mean of those %.2f" % (
    a.folder, len(paths), len(lengths), lengths.mean(), np.median(lengths), np.mean(lengths >= 2), lengths[lengths >= 2].mean()))
