// fit-noise's CSVs (stereo-stats --csv, euroc-stats --csv): ReadCsvColumns returns columns of one length with
// finite values, or throws io::InputError; the statistics fit-noise takes of them (MeasureDifferences,
// FitRowOffset) stay finite, with rates in [0, 1], or throw std::invalid_argument for too little data.
#include <cmath>
#include <cstddef>
#include <stdexcept>

#include "sim/eval/noise_fit.h"
#include "tests/fuzz/fuzz_input.h"
#include "tools/io/csv_columns.h"
#include "tools/io/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, size_t size) {
  using namespace noisevo;
  const std::string& path = fuzz::WriteInput(data, size, ".csv");
  try {
    const auto columns = io::ReadCsvColumns(path, {"dv"}, {"ul", "octave"});
    const std::vector<double>& dv = columns.at("dv");
    for (const auto& [name, v] : columns) {
      fuzz::Check(v.size() == dv.size(), "columns of different lengths");
      for (double x : v) fuzz::Check(std::isfinite(x), "a value that is not finite");
    }
    const eval::DifferenceStatistics s = eval::MeasureDifferences(dv, 5.0);
    fuzz::Check(s.n >= 0 && s.n <= static_cast<int>(dv.size()), "a count beyond the rows");
    fuzz::Check(!(s.gross_rate < 0) && !(s.gross_rate > 1), "a gross rate outside [0, 1]");
    if (columns.count("ul") && dv.size() >= 20) {
      const eval::RowOffset r = eval::FitRowOffset(dv, columns.at("ul"), 600.0, 5.0);
      fuzz::Check(!r.used || (std::isfinite(r.intercept_px) && std::isfinite(r.slope)), "a row offset not finite");
    }
  } catch (const io::InputError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
