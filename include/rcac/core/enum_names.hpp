// Names of enumerators, one table per enumeration: the canonical name (what to_string gives) and at
// most one alias (another spelling from_string accepts, e.g. the paper's "n1" for the hard
// deadzone 𝒩₁). Each enumeration's header defines its table next to the enumeration; to_string,
// to_alias and from_string below are derived from it, so a name is written once and parsing and
// printing cannot disagree.
//
// No allocation, no exceptions, constexpr: usable on a flight controller (a parser of a parameter
// store can call from_string on the bytes it holds, with their length).
#pragma once

#include <cstddef>

namespace rcac {

/// One enumerator: its value, its canonical name and an optional second spelling (nullptr: none).
template <class E>
struct EnumName {
  E value;            ///< the enumerator
  const char* name;   ///< its canonical name (to_string)
  const char* alias;  ///< another spelling from_string accepts (to_alias), or nullptr
};

namespace detail {

/// s[0, n) equals the NUL-terminated `literal`.
constexpr bool same_text(const char* s, std::size_t n, const char* literal) noexcept {
  std::size_t i = 0;
  for (; i < n; ++i) {
    if (literal[i] == '\0' || literal[i] != s[i]) return false;
  }
  return literal[i] == '\0';
}

/// The length of a NUL-terminated string.
constexpr std::size_t text_length(const char* s) noexcept {
  std::size_t n = 0;
  while (s[n] != '\0') ++n;
  return n;
}

/// The canonical name of `value` in `table`, or "unknown" for a value outside it.
template <class E, std::size_t N>
constexpr const char* enum_to_string(const EnumName<E> (&table)[N], E value) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    if (table[i].value == value) return table[i].name;
  }
  return "unknown";
}

/// The alias of `value` where it has one, else its canonical name ("unknown" outside the table).
template <class E, std::size_t N>
constexpr const char* enum_to_alias(const EnumName<E> (&table)[N], E value) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    if (table[i].value == value) return table[i].alias != nullptr ? table[i].alias : table[i].name;
  }
  return "unknown";
}

/// Sets `out` to the enumerator named s[0, n) (canonical name or alias) and returns true; returns
/// false and leaves `out` alone for any other text.
template <class E, std::size_t N>
constexpr bool enum_from_string(const EnumName<E> (&table)[N], const char* s, std::size_t n, E& out) noexcept {
  if (s == nullptr) return false;
  for (std::size_t i = 0; i < N; ++i) {
    if (same_text(s, n, table[i].name) || (table[i].alias != nullptr && same_text(s, n, table[i].alias))) {
      out = table[i].value;
      return true;
    }
  }
  return false;
}

}  // namespace detail

// The functions of every enumeration E with a name table: E's header declares
// `constexpr const auto& enum_names(E) noexcept` returning its EnumName<E> array, and these find it
// by argument-dependent lookup (E must be declared in namespace rcac).

/// The canonical name of `value` ("unknown" for a value outside E's table).
template <class E, class = decltype(enum_names(E{}))>
constexpr const char* to_string(E value) noexcept {
  return detail::enum_to_string(enum_names(E{}), value);
}

/// The alias of `value` where it has one, else its canonical name (the spelling of a format that
/// uses the aliases, e.g. "n1" for DeadzoneKind::hard).
template <class E, class = decltype(enum_names(E{}))>
constexpr const char* to_alias(E value) noexcept {
  return detail::enum_to_alias(enum_names(E{}), value);
}

/// Sets `out` to the enumerator whose name or alias is text[0, length) and returns true; false
/// (`out` unchanged) for any other text.
template <class E, class = decltype(enum_names(E{}))>
constexpr bool from_string(const char* text, std::size_t length, E& out) noexcept {
  return detail::enum_from_string(enum_names(E{}), text, length, out);
}

/// The same for a NUL-terminated `text` (nullptr: false).
template <class E, class = decltype(enum_names(E{}))>
constexpr bool from_string(const char* text, E& out) noexcept {
  return text != nullptr && detail::enum_from_string(enum_names(E{}), text, detail::text_length(text), out);
}

}  // namespace rcac
