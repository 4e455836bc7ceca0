// Force-included into every test translation unit before Eigen: Eigen's assertions (bounds, sizes,
// and the EIGEN_RUNTIME_NO_MALLOC switch) throw instead of aborting, even in Release builds, so a
// test can show that a forbidden allocation is caught.
#pragma once
#include <stdexcept>

namespace rcac_test {
struct EigenAssertion : std::logic_error {
  using std::logic_error::logic_error;
};
}  // namespace rcac_test

#define eigen_assert(x) \
  do { \
    if (!static_cast<bool>(x)) throw ::rcac_test::EigenAssertion("Eigen assertion failed: " #x); \
  } while (false)
