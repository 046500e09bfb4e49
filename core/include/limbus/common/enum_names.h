// limbus/common/enum_names.h -- one table of names per enum, read both ways.
//
// Each enum that appears in a file or on the command line has one constexpr
// table of {name, value}; ToString, the *FromString parsers and the CLI's
// choice lists are all made from it, so a name is typed once.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace limbus {

template <typename E>
struct EnumName {
  std::string_view name;
  E value;
};

// The name of `value` in `table`; "unknown" for a value the table lacks.
template <typename E, size_t N>
std::string NameOf(const EnumName<E> (&table)[N], E value) {
  for (const auto& entry : table)
    if (entry.value == value) return std::string(entry.name);
  return "unknown";
}

// The value named `name` (exact match), if any.
template <typename E, size_t N>
std::optional<E> ValueOf(const EnumName<E> (&table)[N], std::string_view name) {
  for (const auto& entry : table)
    if (entry.name == name) return entry.value;
  return std::nullopt;
}

// The table as (name, value) pairs, in table order: what CLI11's
// CheckedTransformer takes.
template <typename E, size_t N>
std::vector<std::pair<std::string, E>> NamesOf(const EnumName<E> (&table)[N]) {
  std::vector<std::pair<std::string, E>> out;
  for (const auto& entry : table) out.emplace_back(std::string(entry.name), entry.value);
  return out;
}

}  // namespace limbus
