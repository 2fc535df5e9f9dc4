// A CSV of named numeric columns (stereo-stats --csv, euroc-stats --csv, frontend-noise --csv), as fit-noise reads
// it: a header line, then one line a row.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace noisevo::io {

// The named columns as numbers. A missing required column, a column named twice, a short line or a field that is
// not a finite number is an io::InputError naming the file and line; a UTF-8 byte-order mark before the header is
// dropped; empty lines are skipped.
std::map<std::string, std::vector<double>> ReadCsvColumns(const std::string& path, const std::vector<std::string>& required,
                                                          const std::vector<std::string>& optional);

}  // namespace noisevo::io
