// The spellings of a library enumeration for a command-line option (the examples' CLI11 choice
// lists), from the library's name table (rcac/core/enum_names.hpp): the parser and the list of
// accepted values cannot disagree.
#pragma once

#include <iterator>
#include <string>
#include <vector>

#include "rcac/core/enum_names.hpp"

namespace rcac_examples {

/// Which spellings enum_spellings() lists.
enum class Spellings {
  names,            ///< the canonical names ("hard")
  aliases,          ///< each enumerator by its alias where it has one ("n1"), else its name
  names_then_aliases,  ///< the names, then the aliases there are
};

/// The spellings of E's enumerators in the table's order.
template <class E>
std::vector<std::string> enum_spellings(Spellings which) {
  const auto& table = enum_names(E{});
  std::vector<std::string> out;
  for (const auto& entry : table)
    out.push_back(which == Spellings::aliases && entry.alias != nullptr ? entry.alias : entry.name);
  if (which == Spellings::names_then_aliases)
    for (const auto& entry : table)
      if (entry.alias != nullptr) out.push_back(entry.alias);
  return out;
}

}  // namespace rcac_examples
