#!/usr/bin/env bash
# Installs exactly the Debian 12 packages noisevo needs to build, test and plot.
# Run as root (or with sudo) on a fresh machine; it is safe to run again.
set -euo pipefail
packages=(
  cmake ninja-build g++ git ccache      # toolchain; ccache: rebuilds of unchanged files come from its cache
  libeigen3-dev                         # Eigen 3.4: all linear algebra
  libceres-dev                          # Ceres 2.1: refinement
  libopencv-dev                         # OpenCV 4.6: image front end and the solvePnPRansac comparison only
  libyaml-cpp-dev                       # scenario and sweep files
  nlohmann-json3-dev                    # JSON reports
  libcli11-dev                          # command line
  libgtest-dev libgmock-dev             # tests
  libbenchmark-dev                      # benchmarks
  libopengv-dev                         # OpenGV: the second peer (absolute-pose RANSAC) in the benchmarks
  libboost-math-dev                     # Boost.Math: Student-t quantiles for the CIs
  clang libclang-rt-14-dev              # libFuzzer harnesses (tests/fuzz, scripts/fuzz.sh); the runtime is only a Recommends
  python3-scipy                         # independent recomputation of summary.csv in the tests; tools/tsukuba_budget.py
  python3 python3-matplotlib python3-numpy  # the plot command
  pybind11-dev python3-dev              # the Python module (tools/python)
  python3-pytest python3-pandas python3-yaml  # its tests (scenario files read as YAML), sweeps as DataFrames
  python3-opencv                        # the Python example that tests OpenCV's PnP with noisevo.testing; tools/tsukuba_budget.py (SGBM, warps)
  slurm-wlm munge                       # the job-array scripts (scripts/slurm), tested on a one-node cluster
)
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# With recommends, as the machine the suite was developed and run on had them.
$SUDO apt-get install -y -qq "${packages[@]}" >/dev/null
echo "setup: installed ${#packages[@]} Debian packages"
