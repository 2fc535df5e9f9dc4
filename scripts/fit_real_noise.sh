#!/usr/bin/env bash
# Remakes scenarios/kitti_measured.yaml and scenarios/euroc_measured.yaml from the real images in ../shared/data:
# the A-KAZE stereo matches' vL - vR (and, on EuRoC, the repeated detections of consecutive frames), fitted by
# noisevo fit-noise (docs/real-data.md). About a minute. usage: scripts/fit_real_noise.sh [NOISEVO]
set -euo pipefail
cd "$(dirname "$0")/.."
noisevo=${1:-build/release/tools/noisevo}
data=../shared/data
out=results/real_noise
mkdir -p "$out"
"$noisevo" stereo-stats --left "$data/kitti/seq00_stereo_pair/left.png" --right "$data/kitti/seq00_stereo_pair/right.png" \
  --csv "$out/kitti00_vdiff.csv"
"$noisevo" fit-noise --stereo "$out/kitti00_vdiff.csv" --base scenarios/kitti_like.yaml --name kitti_measured \
  --note "CSV: noisevo stereo-stats on ../shared/data/kitti/seq00_stereo_pair (scripts/fit_real_noise.sh)" \
  --report "$out/kitti_measured.json" --out scenarios/kitti_measured.yaml
"$noisevo" euroc-stats --euroc "$data/euroc/V1_01_micro" --csv "$out/euroc_vdiff.csv" \
  --temporal-csv "$out/euroc_temporal.csv"
"$noisevo" fit-noise --stereo "$out/euroc_vdiff.csv" --temporal "$out/euroc_temporal.csv" \
  --base scenarios/euroc_like.yaml --name euroc_measured \
  --note "CSVs: noisevo euroc-stats on ../shared/data/euroc/V1_01_micro, all 95 pairs (scripts/fit_real_noise.sh)" \
  --report "$out/euroc_measured.json" --out scenarios/euroc_measured.yaml
