#pragma once
// A process or method chosen by name in the scene (the neXtSIM-DG convention of the design): each
// factory keeps one table of {name, maker}, and both the schema's list of choices (scene-keys, the
// parser's check) and the factory read that table, so a choice cannot be listed without being
// buildable, nor built without being listed.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace seaice {

// One row of a factory's table: the scene name and a function pointer that builds it.
template <class Maker>
struct NamedChoice {
  const char* name;
  Maker make;
};

// The names of a table, in its order (the order scene-keys prints).
template <class Maker, std::size_t N>
std::vector<std::string> choiceNames(const NamedChoice<Maker> (&table)[N]) {
  std::vector<std::string> names;
  names.reserve(N);
  for (const auto& entry : table) names.emplace_back(entry.name);
  return names;
}

// "a, b, c": the names for an error message.
template <class Maker, std::size_t N>
std::string choiceList(const NamedChoice<Maker> (&table)[N]) {
  std::string list;
  for (const auto& entry : table) list += (list.empty() ? "" : ", ") + std::string(entry.name);
  return list;
}

// The maker named `name`, or nullptr when the table has none of that name.
template <class Maker, std::size_t N>
const Maker* findChoice(const NamedChoice<Maker> (&table)[N], std::string_view name) {
  for (const auto& entry : table) {
    if (name == entry.name) return &entry.make;
  }
  return nullptr;
}

}  // namespace seaice
