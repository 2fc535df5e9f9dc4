// The range of an option's values, declared once as a constant beside the option (robust/initialise.h,
// refine/refine.h): its Check() tests it, and the option table (estimators/options) carries it to --help,
// `noisevo options` (text, JSON and the Markdown of docs/command-line.md) and the property tests. Like
// enum_names.h, it lives here because both estimator libraries use it and neither may include the other.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace noisevo {

struct ValueRange {
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;
  const char* units = "";  // "px", "m", "frames" or ""
  const char* note = "";   // what a special value means, e.g. "0: off", "inf: no limit"

  // False for NaN.
  constexpr bool Contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  // "(0, 100] px"
  std::string Text() const {
    std::string t = std::string(lo_open ? "(" : "[") + Number(lo) + ", " + Number(hi) + (hi_open ? ")" : "]");
    if (*units) t += std::string(" ") + units;
    return t;
  }
  // "(0, inf] px (inf: no limit)"
  std::string TextWithNote() const { return Text() + (*note ? std::string(" (") + note + ")" : std::string()); }
  // "name: must be in (0, 100] px (note)"
  std::string Message(const std::string& name) const { return name + ": must be in " + TextWithNote(); }

 private:
  // Whole numbers in digits (10000000, not 1e+07), others as %g, infinity as inf.
  static std::string Number(double v) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[40];
    if (v == std::floor(v) && std::abs(v) < 1e15)
      std::snprintf(buf, sizeof buf, "%.0f", v);
    else
      std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }
};

}  // namespace noisevo
