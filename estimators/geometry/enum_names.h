// Name tables of the option enums, one template for all of them. Each option enum E specialises
// EnumNameTable<E> beside its declaration with kNames, every value and its name in declaration order; ToString,
// parsing, the name lists of help texts and errors, and the option table (estimators/options) derive from it.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace noisevo {

template <typename E>
struct EnumNameTable;  // static constexpr std::pair<E, const char*> kNames[] = {...};

template <typename E>
concept NamedEnum = requires { EnumNameTable<E>::kNames; };

template <NamedEnum E>
const char* ToString(E e) {
  for (const auto& [value, name] : EnumNameTable<E>::kNames)
    if (value == e) return name;
  return "?";
}

template <NamedEnum E>
bool ParseEnum(std::string_view text, E* out) {
  for (const auto& [value, name] : EnumNameTable<E>::kNames)
    if (text == name) {
      *out = value;
      return true;
    }
  return false;
}

// Every name, in declaration order, joined by `separator`.
template <NamedEnum E>
std::string EnumNames(const char* separator = ", ") {
  std::string s;
  for (const auto& [value, name] : EnumNameTable<E>::kNames) s += (s.empty() ? "" : separator) + std::string(name);
  return s;
}

// Every value, in declaration order (so a list of "every method" cannot miss one).
template <NamedEnum E>
std::vector<E> EnumValues() {
  std::vector<E> v;
  for (const auto& [value, name] : EnumNameTable<E>::kNames) v.push_back(value);
  return v;
}

template <NamedEnum E>
std::vector<std::string> EnumNameList() {
  std::vector<std::string> v;
  for (const auto& [value, name] : EnumNameTable<E>::kNames) v.emplace_back(name);
  return v;
}

}  // namespace noisevo
