#!/usr/bin/env bash
# The command line on the real KITTI images of ../shared/data. usage: cli_real_images_test.sh NOISEVO SOURCE_DIR PYTHON
# Exits 77 (CTest: skipped) when ../shared/data is absent; when it is there but the files this test needs are not, or
# when CI=true and it is absent, the test fails: a check that silently did not run is not a pass.
noisevo=$1
src=$2
python=$3
source "$src/tests/lib.sh"

# A KITTI-layout fixture of three identical stereo frames of sequence 00, so the true motion is zero.
shared="$src/../shared/data"
data="$shared/kitti"
if [ ! -d "$shared" ]; then
  if [ "${CI:-}" = true ]; then echo "FAIL ../shared/data is absent in CI"; exit 1; fi
  echo "skip: ../shared/data is absent"; exit 77
fi
for f in seq00_stereo_pair/left.png seq00_stereo_pair/right.png seq00_stereo_pair/000001.png calib/calib_00-02.txt; do
  [ -f "$data/$f" ] || { echo "FAIL ../shared/data is present but $data/$f is missing"; exit 1; }
done
{
  fx="$work/kitti"
  mkdir -p "$fx/sequences/00/image_0" "$fx/sequences/00/image_1"
  for k in 000000 000001 000002; do
    cp "$data/seq00_stereo_pair/left.png" "$fx/sequences/00/image_0/$k.png"
    cp "$data/seq00_stereo_pair/right.png" "$fx/sequences/00/image_1/$k.png"
  done
  cp "$data/calib/calib_00-02.txt" "$fx/sequences/00/calib.txt"
  check matches 0 "$noisevo" matches --kitti "$fx" --seq 00 --out "$work/real"
  [ -f "$work/real/matches/000002.csv" ] || { echo "FAIL matches wrote no pair 2"; failures=$((failures + 1)); }
  check vo_kitti 0 "$noisevo" vo --kitti "$fx" --seq 00 --init msac --refine motion --out "$work/real_est.txt"
  "$python" - "$work/real_est.txt" <<'PY' || { echo "FAIL vo --kitti: identical frames should give zero motion"; failures=$((failures + 1)); }
import sys
lines = [l.split() for l in open(sys.argv[1]) if l.strip()]
assert len(lines) == 3
for l in lines:
    v = [float(x) for x in l]
    assert abs(v[3]) < 1e-6 and abs(v[7]) < 1e-6 and abs(v[11]) < 1e-6, v
PY
  check vo_sequence_from_matches 0 "$noisevo" vo --sequence "$work/real" --out "$work/real_est2.txt"
  check stereo_stats 0 "$noisevo" stereo-stats --left "$data/seq00_stereo_pair/left.png" --right "$data/seq00_stereo_pair/right.png"
  grep -q "robust sigma" "$work/out" || { echo "FAIL stereo-stats output"; failures=$((failures + 1)); }
  check temporal_stats 0 "$noisevo" temporal-stats "$data/seq00_stereo_pair/left.png" "$data/seq00_stereo_pair/000001.png"
  check matches_bad_seq 2 "$noisevo" matches --kitti "$fx" --seq 09 --out "$work/real9"
  expect_stderr matches_bad_seq "sequences/09: no such KITTI sequence folder"
  check matches_bad_range 2 "$noisevo" matches --kitti "$fx" --seq 00 --first 1 --last 7 --out "$work/real9"
}

# BA + inlier noise on the real highway pairs of KITTI 01 whose EM converges at rate 0.974 (frames 27..29): no
# failed pair (it stopped at 200 EM iterations before), and --report names every pair.
seq01="$shared/kitti/odometry_51"
if [ -d "$seq01/sequences/01" ]; then
  check ba_noise_real_01 0 "$noisevo" vo --kitti "$seq01" --seq 01 --first 27 --last 29 --init msac --refine ba_noise \
    --out "$work/ba_noise_01.txt" --report "$work/ba_noise_01.json"
  grep -q "2 pairs, 0 failed" "$work/out" || fail "ba_noise on KITTI 01 frames 27..29: $(grep failed "$work/out")"
  "$python" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert len(r["pairs"]) == 2 and all(p["success"] for p in r["pairs"])' \
    "$work/ba_noise_01.json" || fail "ba_noise on KITTI 01: the report"
  # With the LIBVISO2 weights the ML scatter had no maximum on pair 2 of 01 (its EM drove an eigenvalue to 0 and
  # did not converge in 1000 iterations); the inverse-Wishart prior (docs/refinement.md) makes it converge.
  check ba_noise_weights_real_01 0 "$noisevo" vo --kitti "$seq01" --seq 01 --first 1 --last 3 --init msac \
    --refine ba_noise --weights viso2 --out "$work/ba_noise_w01.txt"
  grep -q "2 pairs, 0 failed" "$work/out" || fail "ba_noise + weights on KITTI 01 frames 1..3: $(grep failed "$work/out")"
else
  fail "../shared/data is present but kitti/odometry_51/sequences/01 is missing"
fi

# The real per-pair errors of KITTI 06 (frames 0..6) against an independent recomputation from the pose files: the
# report's against_truth (mean and 95% CI) is what numpy and scipy get from poses.txt and the estimated poses.
if [ -d "$seq01/sequences/06" ]; then
  check matches_real_06 0 "$noisevo" matches --kitti "$seq01" --seq 06 --last 6 --out "$work/real06"
  # Feature tracks (issue 27): a row whose track continues from the pair before starts where that pair's row ended
  # (its frame k-1 measurement is that row's frame k one, to the file's 1e-4 px), no track is in a pair twice, and
  # a track that does not continue is new.
  "$python" - "$work/real06/matches" <<'PY' || fail "matches: the track column on KITTI 06 frames 0..6"
import csv, os, sys
d = sys.argv[1]
pairs = [list(csv.DictReader(open(os.path.join(d, "%06d.csv" % k)))) for k in range(1, 7)]
seen, continued = set(), 0
for k, rows in enumerate(pairs):
    ids = [int(r["track"]) for r in rows]
    assert len(ids) == len(set(ids)) and min(ids) >= 0, k
    before = {int(r["track"]): r for r in pairs[k - 1]} if k else {}
    for r in rows:
        t = int(r["track"])
        if t in before:
            continued += 1
            for a, b in (("ul_prev", "ul"), ("ur_prev", "ur"), ("v_prev", "v")):
                assert abs(float(r[a]) - float(before[t][b])) < 1e-3, (k, t, a)
        else:
            assert t not in seen, (k, t)  # a new track never reuses an id
        seen.add(t)
assert continued > 200, continued  # KITTI 06 at bucketing 50 px x 2: most features continue
print("tracks: %d ids, %d continued rows over 6 pairs" % (len(seen), continued))
PY
  check vo_real_06 0 "$noisevo" vo --sequence "$work/real06" --init msac --refine ba --out "$work/real06_est.txt" \
    --report "$work/real06.json"
  grep -q "against the ground truth, per pair (6)" "$work/out" || fail "vo --sequence: no per-pair errors printed"
  /usr/bin/python3 - "$work/real06/poses.txt" "$work/real06_est.txt" "$work/real06.json" <<'PY' || fail "vo: per-pair errors differ from the recomputation"
import json, sys
import numpy as np
from scipy import stats
load = lambda p: [np.vstack([np.array(l.split(), float).reshape(3, 4), [0, 0, 0, 1]]) for l in open(p) if l.strip()]
gt, est = load(sys.argv[1]), load(sys.argv[2])
a = json.load(open(sys.argv[3]))["against_truth"]
t, r = [], []
for k in range(1, len(gt)):
    G = np.linalg.inv(gt[k]) @ gt[k - 1]   # true curr_from_prev
    E = np.linalg.inv(est[k]) @ est[k - 1]  # estimated, from the chained poses
    t.append(1000 * np.linalg.norm(E[:3, 3] - G[:3, 3]))
    c = (np.trace(E[:3, :3] @ G[:3, :3].T) - 1) / 2
    r.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
t, r = np.array(t), np.array(r)
ci = lambda x: stats.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x))
assert a["pairs"] == len(t) == 6, a
assert abs(a["trans_err_mm_mean"] - t.mean()) < 1e-4 and abs(a["trans_err_mm_ci95"] - ci(t)) < 1e-4, (a, t.mean(), ci(t))
assert abs(a["rot_err_deg_mean"] - r.mean()) < 1e-5 and abs(a["rot_err_deg_ci95"] - ci(r)) < 1e-5, (a, r.mean(), ci(r))
print("per pair: %.2f +- %.2f mm, %.4f +- %.4f deg (recomputed)" % (t.mean(), ci(t), r.mean(), ci(r)))
PY
else
  fail "../shared/data is present but kitti/odometry_51/sequences/06 is missing"
fi

# A right-camera-only k1 error (issue 24): rectifying the real EuRoC pairs with k1_right + 0.01 moves the median
# vL - vR of the left 20% of the columns to about 0.69 px (centre 0.12, right 0.04), and the simulator's per-camera
# model (calibration_bias.right.k1, with the residual distortion that error leaves) predicts each band within 0.1 px
# (measured 0.641, 0.124, 0.041).
euroc="$shared/euroc/V1_01_micro"
if [ -d "$euroc/mav0" ]; then
  check euroc_k1_right 0 "$noisevo" euroc-stats --euroc "$euroc" --inject k1_right=0.01 --injection-csv "$work/inj.csv"
  "$python" - "$work/inj.csv" <<'PY' || fail "euroc-stats --inject k1_right=0.01: real against the simulator's prediction"
import csv, sys
rows = {r["injection"]: r for r in csv.DictReader(open(sys.argv[1]))}
r = rows["k1_right=0.01"]
bands = ("left20", "centre60", "right20")
real = [float(r["dv_median_" + b]) for b in bands]
predicted = [float(r["predicted_dv_median_" + b]) for b in bands]
print("median vL - vR by band, real", real, "predicted", predicted)
assert 0.5 < real[0] < 0.9 and abs(real[1]) < 0.2 and abs(real[2]) < 0.1, real
assert all(abs(a - b) < 0.1 for a, b in zip(real, predicted)), (real, predicted)
PY
else
  fail "../shared/data is present but euroc/V1_01_micro is missing"
fi

# New Tsukuba through the reader's verified convention (the track is the left camera: tsukuba_convention_test) and
# the front end docs/real-data.md recommends for CG images (every A-KAZE feature, the stereo patch test).
# Frames 201..205: every step within 3% of the ground truth's length and 1 deg of its direction (measured
# 0.977-0.991 and 0.14-0.34 deg; the default front end gives 0.92-0.95 and 1.4-2.6 deg, because of the matches
# at depth discontinuities). Frames 1..5, where the camera moves 0.03-0.19 mm a frame: every pair within 1 mm
# (measured 0.04-0.18 mm).
cg=(--illumination daylight --akaze-threshold 0.0001 --bucket-size 0 --min-stereo-ncc 0.9)
for frames in 00201-00205 00001-00005; do
  tsukuba="$shared/tsukuba/stereo_$frames/NewTsukubaStereoDataset"
  if [ ! -d "$tsukuba" ]; then
    fail "../shared/data is present but tsukuba/stereo_$frames is missing"
    continue
  fi
  check "matches_tsukuba_$frames" 0 "$noisevo" matches --tsukuba "$tsukuba" "${cg[@]}" --out "$work/ts_$frames"
  check "vo_tsukuba_$frames" 0 "$noisevo" vo --sequence "$work/ts_$frames" --init msac --refine ba \
    --out "$work/ts_est_$frames.txt"
  "$python" - "$work/ts_$frames/poses.txt" "$work/ts_est_$frames.txt" "$frames" <<'PY' || fail "vo on New Tsukuba $frames: steps against the ground truth"
import sys
import numpy as np
load = lambda p: [np.vstack([np.array(l.split(), float).reshape(3, 4), [0, 0, 0, 1]]) for l in open(p) if l.strip()]
gt, est = load(sys.argv[1]), load(sys.argv[2])
assert len(gt) == len(est) == 5
for k in range(1, 5):
    g = (np.linalg.inv(gt[k]) @ gt[k - 1])[:3, 3]
    e = (np.linalg.inv(est[k]) @ est[k - 1])[:3, 3]
    angle = np.degrees(np.arccos(np.clip(g @ e / np.linalg.norm(g) / np.linalg.norm(e), -1, 1)))
    ratio = np.linalg.norm(e) / np.linalg.norm(g)
    error_mm = 1000 * np.linalg.norm(e - g)
    print("%s pair %d: direction %.2f deg, length ratio %.3f, error %.3f mm" % (sys.argv[3], k, angle, ratio, error_mm))
    if sys.argv[3] == "00201-00205":
        assert angle < 1 and 0.97 < ratio < 1.03, (k, angle, ratio)
    else:
        assert error_mm < 1, (k, error_mm)
PY
done
# The budget study's smoke run (9 s): it completes, and its stage-3 rows keep the order the budget explains (the
# matches at discontinuities worst, the patch test within 3% of the track and no further from it than every match).
if "$python" "$src/tools/tsukuba_budget.py" --noisevo "$noisevo" --tsukuba "$shared/tsukuba" --out "$work/budget" >/dev/null; then
  "$python" - "$work/budget/budget.md" <<'PY' || fail "tsukuba_budget.py: the stage-3 rows"
import re, sys
rows = {}
for line in open(sys.argv[1]):
    m = re.match(r"(.+?)\s{2,}([0-9.]+) \(", line)
    if m:
        rows[m.group(1).strip()] = float(m.group(2))
every, edges = rows["every match"], rows["near discontinuities only"]
ncc = rows["--min-stereo-ncc 0.9 (the front end's own test)"]
dense = rows["dense photometric 6-DOF, frame 201 -> 202..205"]
print("budget: every %.3f, edges %.3f, patch test %.3f, dense %.3f" % (every, edges, ncc, dense))
assert edges < every < ncc and abs(ncc - 1) < 0.03 and abs(dense - 1) < 0.03, rows
PY
else
  fail "tools/tsukuba_budget.py exited non-zero"
fi

finish
