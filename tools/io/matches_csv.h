// Matches files (CONVENTIONS.md): CSV with a header row; required columns ul_prev,ur_prev,v_prev,ul,ur,v in
// any order; optional inlier (0/1 ground truth, never read by estimators) and id; any other column is
// ignored; '#' starts a comment line.
//
// The simulator also writes the truth of every row as extra columns (docs/file-formats.md): kind, the
// noise-free measurements *_clean and the row's 3D point x_prev,y_prev,z_prev in frame k-1.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "estimators/geometry/stereo_rig.h"
#include "sim/simulator.h"

namespace noisevo::io {

struct MatchesTable {
  std::vector<StereoMatch> matches;
  std::vector<int> inlier;  // empty when the file has no inlier column; else 0/1 per row
  std::vector<long> id;     // empty when the file has no id column
  // Empty when the file has no track column; else each row's feature track (the same id in every pair the
  // feature is matched in), -1 for a row of no track (docs/file-formats.md).
  std::vector<std::int64_t> track;
};

// Throws InputError naming the file and line: missing required column, a row with a different number of
// fields than the header, a field that is not a number. Non-finite numbers (nan, inf) are read as they are:
// the estimators reject such rows and count them.
MatchesTable ReadMatches(const std::string& path);

// The CSV text of a simulated pair, with the truth columns.
std::string FormatSimulatedMatches(const sim::SimulatedPair& pair);

}  // namespace noisevo::io
