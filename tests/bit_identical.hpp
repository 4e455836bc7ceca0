// Exact equality of two objects of the same type, bit for bit (for θ and P a rejected step must not
// touch, and for results that must be the same computation; no -Wfloat-equal).
#pragma once

#include <cstring>

namespace rcac_test {

template <class A, class B>
bool bit_identical(const A& a, const B& b) {
  static_assert(sizeof(a) == sizeof(b), "same type expected");
  return std::memcmp(&a, &b, sizeof(a)) == 0;
}

}  // namespace rcac_test
