// Name tables of the option enums: one ToString(E) per enum (found by argument-dependent lookup) and a
// table of every value; parsing and the "one of a, b, c" lists of help texts and errors derive from them.
#pragma once

#include <cstddef>
#include <string>

namespace noisevo {

template <typename E, std::size_t N>
bool ParseByName(const std::string& text, const E (&all)[N], E* out) {
  for (E e : all) {
    if (text == ToString(e)) {
      *out = e;
      return true;
    }
  }
  return false;
}

template <typename E, std::size_t N>
std::string JoinNames(const E (&all)[N], const char* separator) {
  std::string s;
  for (E e : all) s += (s.empty() ? "" : separator) + std::string(ToString(e));
  return s;
}

}  // namespace noisevo
