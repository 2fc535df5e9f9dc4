// Initialise + Refine on arbitrary rows. A simulated KITTI-like pair (60 exact rows, made once) is the raw
// material; the input chooses the method, the refinement and options, and then for each row which base row it
// copies and how it breaks it: NaN, +-Inf, huge values, zero or negative disparity, a duplicate of the
// previous row, a point collinear with the previous ones, a gross shift (an outlier), or a sub-pixel nudge.
// So N < 4, 99% outliers, duplicates and degenerate geometry are all reached.
//
// Contract: never a crash, a hang or an exception; a successful report has a finite motion, at least 4
// inliers (N_s; 6 for LIBVISO2), indices in range, sorted and unique; a failed report has a reason. The same
// holds for the refinement, whose success also requires a finite covariance or none (NaN) at all, never a NaN
// pose.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "estimators/refine/refine.h"
#include "estimators/robust/initialise.h"
#include "sim/simulator.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

using namespace noisevo;

struct Base {
  sim::Scenario scenario;
  std::vector<StereoMatch> rows;
};

const Base& TheBase() {
  static const Base base = [] {
    Base b;
    b.scenario.trajectory.frames = 3;
    b.scenario.noise.sigma_px = 0.0;
    b.scenario.outliers.rate = 0.0;
    b.scenario.scene.points_per_pair = 60;
    b.rows = sim::SequenceSimulator(b.scenario).SimulatePair(1).matches;
    return b;
  }();
  return base;
}

class Bytes {
 public:
  Bytes(const unsigned char* d, size_t n) : d_(d), n_(n) {}
  bool empty() const { return i_ >= n_; }
  unsigned Next() { return i_ < n_ ? d_[i_++] : 0u; }

 private:
  const unsigned char* d_;
  size_t n_, i_ = 0;
};

double Broken(unsigned op, double value) {
  switch (op) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return -std::numeric_limits<double>::infinity();
    case 3:
      return 1e308;
    case 4:
      return -1e300;
    default:
      return value;
  }
}

void CheckInliers(const std::vector<int>& inliers, int n, size_t minimum) {
  fuzz::Check(inliers.size() >= minimum, "a successful estimate with fewer inliers than a minimal sample");
  for (size_t i = 0; i < inliers.size(); ++i) {
    fuzz::Check(inliers[i] >= 0 && inliers[i] < n, "an inlier index out of range");
    fuzz::Check(i == 0 || inliers[i - 1] < inliers[i], "inlier indices not sorted and unique");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, size_t size) {
  const Base& base = TheBase();
  Bytes in(data, size);
  InitOptions io;
  io.method = static_cast<InitMethod>(in.Next() % 8);
  io.solver = static_cast<MinimalSolver>(in.Next() % 3);
  const unsigned flags = in.Next();
  io.adaptive = flags & 1;
  io.viso2_weights = flags & 2;
  io.orsa = flags & 4;
  io.stopping = (flags & 32) ? StoppingRule::kExact : StoppingRule::kStandard;
  io.local_optimisation = flags & 64;  // refused (a failed report) for the non-threshold scorers
  io.sprt = flags & 128;
  const unsigned more = in.Next();
  io.sampling = (more & 1) ? Sampling::kProsac : Sampling::kUniform;  // fails without distances on every row
  io.magsac_sigma_max_px = 0.5 + (more >> 1) % 16;
  io.iterations = 1 + static_cast<int>(in.Next() % 32);
  io.threshold_px = 0.25 + 0.05 * (in.Next() % 100);
  io.seed = in.Next();
  RefineOptions ro;
  ro.strategy = static_cast<RefineStrategy>(in.Next() % 4);
  ro.viso2_weights = io.viso2_weights;
  ro.classification = (flags & 8) ? Classification::kPaper : Classification::kTwoView;
  ro.backend = (flags & 16) ? SolverBackend::kCeres : SolverBackend::kLevenbergMarquardt;
  ro.max_iterations =
      1 + static_cast<int>(in.Next() % 8);  // enough to reach every branch, fast enough for 1e6 runs
  // BA + noise's EM at most 1..16 rounds (its own default, 1000, made a non-converging input cost seconds and
  // held a campaign to 70 executions/s); its convergence and its failure to converge are both reached.
  ro.max_em_iterations = 1 + static_cast<int>(in.Next() % 16);
  std::vector<StereoMatch> rows;
  while (!in.empty() && rows.size() < 80) {
    const unsigned pick = in.Next(), op = in.Next(), arg = in.Next();
    StereoMatch m = base.rows[pick % base.rows.size()];
    double* v[6] = {&m.prev.x(), &m.prev.y(), &m.prev.z(), &m.curr.x(), &m.curr.y(), &m.curr.z()};
    switch (op % 10) {
      case 0:  // a special value in one coordinate
        *v[arg % 6] = Broken((arg / 6) % 5, *v[arg % 6]);
        break;
      case 1:  // zero disparity, in one frame
        if (arg & 1)
          m.prev.y() = m.prev.x();
        else
          m.curr.y() = m.curr.x();
        break;
      case 2:  // negative disparity
        m.curr.y() = m.curr.x() + 1 + arg;
        break;
      case 3:  // a duplicate of the previous row
        if (!rows.empty()) m = rows.back();
        break;
      case 4:  // collinear: on the line through the previous two rows' measurements
        if (rows.size() >= 2) {
          const double t = (arg - 128) / 16.0;
          m.prev = rows[rows.size() - 2].prev + t * (rows.back().prev - rows[rows.size() - 2].prev);
          m.curr = rows[rows.size() - 2].curr + t * (rows.back().curr - rows[rows.size() - 2].curr);
        }
        break;
      case 5:  // a gross outlier
        *v[arg % 6] += 5.0 + (arg % 97) * 7.0;
        break;
      case 6:  // a sub-pixel nudge
        *v[arg % 6] += (arg - 128) / 256.0;
        break;
      default:  // the exact row
        break;
    }
    // A descriptor distance: unknown, or a small integer (PROSAC's ranking, with ties).
    m.distance = (op / 10) % 4 == 0 ? std::numeric_limits<double>::quiet_NaN() : static_cast<double>(arg % 120);
    rows.push_back(m);
  }
  const int n = static_cast<int>(rows.size());
  const InitReport init = Initialise(rows, base.scenario.rig, io);
  if (init.success) {
    fuzz::Check(
        init.curr_from_prev.rotation.coeffs().allFinite() && init.curr_from_prev.translation.allFinite(),
        "a successful initialisation with a non-finite motion");
    CheckInliers(init.inliers, n, io.method == InitMethod::kViso2 ? 6 : 4);
  } else {
    fuzz::Check(!init.failure.empty(), "a failed initialisation without a reason");
  }
  if (!init.success) return 0;
  const RefineReport r = Refine(rows, base.scenario.rig, init, ro);
  if (r.success) {
    fuzz::Check(r.curr_from_prev.rotation.coeffs().allFinite() && r.curr_from_prev.translation.allFinite(),
                "a successful refinement with a non-finite motion");
    fuzz::Check(r.motion_covariance.allFinite() || r.motion_covariance.hasNaN(),
                "a covariance that is partly infinite");
    for (size_t i = 0; i < r.inliers.size(); ++i) {
      fuzz::Check(r.inliers[i] >= 0 && r.inliers[i] < n, "a refined inlier index out of range");
      fuzz::Check(i == 0 || r.inliers[i - 1] < r.inliers[i], "refined inliers not sorted and unique");
    }
  } else {
    fuzz::Check(!r.failure.empty(), "a failed refinement without a reason");
  }
  return 0;
}
