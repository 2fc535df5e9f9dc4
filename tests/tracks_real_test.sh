#!/usr/bin/env bash
# Feature tracks on real images. usage: tracks_real_test.sh NOISEVO SOURCE_DIR
# (1) noisevo's front end chains the same left-image tracks as tests/reference/opencv_tracks.py (the independent OpenCV
#     Python implementation whose mean length the simulator's tracks.mean_length takes) on the real KITTI 07 frames:
#     the same tracks, the same lengths.
# (2) The sliding window on the front end's tracks of the real KITTI 06 frames 0..15 (vo --kitti, which links them)
#     solves every window and does not do worse than two-view BA on the same matches (it was 10x worse when a track
#     chained through a wrong temporal match joined two scene points).
# (3) temporal-stats refuses an impossible --track-max-px with exit 2 naming it.
# Exits 77 (CTest: skipped) when ../shared/data is absent; fails when it is absent in CI (CI=true).
noisevo=$1
src=$2
python=/usr/bin/python3
source "$src/tests/lib.sh"
data="$src/../shared/data/kitti"
if [ ! -d "$data/seq07_left/image_0" ] || [ ! -d "$data/odometry_51/sequences/06" ]; then
  if [ "${CI:-}" = true ]; then echo "FAIL ../shared/data/kitti is absent in CI"; exit 1; fi
  echo "skip: ../shared/data/kitti is absent"; finish; exit 77
fi
check temporal_stats 0 "$noisevo" temporal-stats "$data"/seq07_left/image_0/*.png
grep '^tracks:' "$work/out" >"$work/ours"
check measure_tracks 0 "$python" "$src/tests/reference/opencv_tracks.py" "$data/seq07_left/image_0"
cp "$work/out" "$work/theirs"
"$python" - "$work/ours" "$work/theirs" <<'PY' || fail "the front end's tracks differ from tests/reference/opencv_tracks.py's"
import re, sys
ours, theirs = open(sys.argv[1]).read(), open(sys.argv[2]).read()
o = re.search(r"tracks: (\d+) born .* length mean ([0-9.]+), median (\d+), share >= 2 frames ([0-9.]+), "
              r"mean of those ([0-9.]+)", ours)
t = re.search(r"(\d+) tracks ended inside; length mean ([0-9.]+), median (\d+), share >= 2 frames ([0-9.]+), "
              r"mean of those ([0-9.]+)", theirs)
assert o and t, (ours, theirs)
print("noisevo: %s tracks, mean %s, share >= 2 %s, mean of those %s" % (o[1], o[2], o[4], o[5]))
print("opencv_tracks.py: %s tracks, mean %s, share >= 2 %s, mean of those %s" % (t[1], t[2], t[4], t[5]))
assert [o[i] for i in range(1, 6)] == [t[i] for i in range(1, 6)]
PY
for refine in ba window; do
  check "vo_kitti_06_$refine" 0 "$noisevo" vo --kitti "$data/odometry_51" --seq 06 --last 15 --init msac \
    --refine "$refine" --out "$work/$refine.txt" --report "$work/$refine.json"
done
"$python" - "$work/ba.json" "$work/window.json" <<'PY' || fail "the window on real KITTI 06's tracks"
import json, sys
ba, window = (json.load(open(p)) for p in sys.argv[1:])
assert all(p["window"]["solved"] for p in window["pairs"]), [p["window"] for p in window["pairs"]]
assert max(p["window"]["frames"] for p in window["pairs"]) == 5
b, w = ba["against_truth"]["trans_err_mm_mean"], window["against_truth"]["trans_err_mm_mean"]
print("KITTI 06 frames 0-15, mean per-pair translation error: ba %.2f mm, window %.2f mm" % (b, w))
assert w <= 1.02 * b, (w, b)  # measured: 17.13 and 16.28 mm
PY
check track_max_px_nan 2 "$noisevo" temporal-stats --track-max-px nan "$data"/seq07_left/image_0/00000{0,1}.png
expect_stderr track_max_px_nan "--track-max-px"
finish
