#include "tools/io/csv_columns.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "tools/io/input_error.h"

namespace noisevo::io {

std::map<std::string, std::vector<double>> ReadCsvColumns(const std::string& path, const std::vector<std::string>& required,
                                                          const std::vector<std::string>& optional) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": empty (expected a header line)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  StripUtf8Bom(&line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) {
    if (std::find(header.begin(), header.end(), cell) != header.end())
      throw InputError(Where(path, 1, "header names column '" + cell + "' twice"));
    header.push_back(cell);
  }
  std::map<std::string, int> index;
  for (const auto& name : required) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw InputError(Where(path, 1, "no column '" + name + "' in the header"));
    index[name] = static_cast<int>(it - header.begin());
  }
  for (const auto& name : optional) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it != header.end()) index[name] = static_cast<int>(it - header.begin());
  }
  std::map<std::string, std::vector<double>> columns;
  for (const auto& [name, i] : index) columns[name];
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
    if (cells.size() != header.size())
      throw InputError(Where(path, n, "expected " + std::to_string(header.size()) + " fields, got " +
                                                  std::to_string(cells.size())));
    for (const auto& [name, i] : index) {
      double v = 0;
      if (!ParseDouble(cells[static_cast<size_t>(i)], &v) || !std::isfinite(v))
        throw InputError(Where(path, n, "column '" + name + "': not a finite number: '" +
                                                    cells[static_cast<size_t>(i)] + "'"));
      columns[name].push_back(v);
    }
  }
  if (columns[required.front()].empty()) throw InputError(path + ": no data lines");
  return columns;
}

}  // namespace noisevo::io
