// Configuration errors: returned (never thrown) when a hyperparameter is rejected.
//
// Every configurable object of the library validates its parameters once, in configure(), and
// returns a ConfigError. An empty ConfigError (code == ErrorCode::ok) converts to false, so
//
//     if (auto err = updater.configure(cfg)) { report(err.parameter, err.message); }
//
// reads naturally. The strings are static: no allocation, usable with -fno-exceptions.
#pragma once

#include <cmath>
#include <limits>

#include "rcac/core/enum_names.hpp"
#include "rcac/core/numeric.hpp"

/// rcac's core (include/rcac/core, Eigen only): the RCAC updaters Rcac and MimoRcac, the PID
/// regressors, deadzones, error normalisations, drift protections, and the measurement-path filters
/// and delay line. The layers above live in rcac::control and rcac::vehicle.
namespace rcac {

/// Why configure() rejected a parameter (ConfigError::code).
enum class ErrorCode {
  ok = 0,              ///< accepted: no error
  non_finite,          ///< a parameter is NaN or infinite
  not_positive,        ///< a parameter that must be > 0 is not
  negative,            ///< a parameter that must be >= 0 is not
  out_of_range,        ///< a parameter is outside its documented interval
  not_positive_definite,  ///< a matrix that must be symmetric positive definite is not
  all_zero,            ///< a vector that needs one nonzero entry has none
  inconsistent,        ///< parameters contradict each other (e.g. s2 <= s1)
};

/// The result of a configure(): empty (code == ErrorCode::ok, converts to false) when the parameters
/// were accepted, else the rejected parameter's name and what is wrong with it. Returned, never thrown;
/// the strings are static literals (no allocation, nothing to free).
struct ConfigError {
  ErrorCode code = ErrorCode::ok;  ///< ErrorCode::ok, or why the parameter was rejected
  const char* parameter = "";  ///< the name of the rejected parameter, as in the docs
  const char* message = "";    ///< what is wrong with it

  /// True when a parameter was rejected: `if (auto err = x.configure(p)) …` takes the error branch.
  constexpr explicit operator bool() const noexcept { return code != ErrorCode::ok; }
  /// True when the parameters were accepted (code == ErrorCode::ok).
  constexpr bool ok() const noexcept { return code == ErrorCode::ok; }
};

/// The empty ConfigError: accepted.
constexpr ConfigError config_ok() noexcept { return {}; }
/// A rejection. ConfigError keeps the pointers: `parameter` and `message` must outlive it (string
/// literals, as everywhere in rcac).
constexpr ConfigError config_error(ErrorCode code, const char* parameter, const char* message) noexcept {
  return ConfigError{code, parameter, message};
}

// The checks every configure() repeats, written once so that a parameter's error code and message
// do not depend on which header validates it. Each names `parameter` and reports NaN and ±inf as
// non_finite before the sign test (a NaN fails every comparison and would otherwise read as
// "not positive").

/// x must be finite (a scalar or any Eigen matrix).
template <class T>
ConfigError check_finite(const T& x, const char* parameter) noexcept {
  return all_finite(x) ? config_ok() : config_error(ErrorCode::non_finite, parameter, "must be finite");
}

/// x must be finite and > 0.
template <class Scalar>
ConfigError check_positive(Scalar x, const char* parameter) noexcept {
  if (auto e = check_finite(x, parameter)) return e;
  if (!(x > Scalar(0))) return config_error(ErrorCode::not_positive, parameter, "must be > 0");
  return config_ok();
}

/// The magnitude bound h of the accepted parameter ranges (docs/algorithm.md §4): 2^e, e = half the
/// exponent range of Scalar (float 2^64 ≈ 1.8e19, double 2^512 ≈ 1.3e154), so that the product of two
/// magnitudes within [1/h, h] is a finite normal number.
template <class Scalar>
Scalar config_bound() noexcept {
  return std::ldexp(Scalar(1), std::numeric_limits<Scalar>::max_exponent / 2);
}

/// x must be finite and >= 0 (for an Eigen matrix: every entry).
template <class T>
ConfigError check_nonnegative(const T& x, const char* parameter) noexcept {
  if (auto e = check_finite(x, parameter)) return e;
  bool ok;
  if constexpr (std::is_floating_point<T>::value) {
    ok = x >= T(0);
  } else {
    ok = (x.array() >= typename T::Scalar(0)).all();
  }
  if (!ok) return config_error(ErrorCode::negative, parameter, "must be >= 0");
  return config_ok();
}

/// Human-readable names of the error codes (e.g. "non-finite"); from_string also takes the
/// enumerator's own spelling (e.g. "non_finite").
inline constexpr EnumName<ErrorCode> kErrorCodeNames[] = {
    {ErrorCode::ok, "ok", nullptr},
    {ErrorCode::non_finite, "non-finite", "non_finite"},
    {ErrorCode::not_positive, "not positive", "not_positive"},
    {ErrorCode::negative, "negative", nullptr},
    {ErrorCode::out_of_range, "out of range", "out_of_range"},
    {ErrorCode::not_positive_definite, "not positive definite", "not_positive_definite"},
    {ErrorCode::all_zero, "all zero", "all_zero"},
    {ErrorCode::inconsistent, "inconsistent", nullptr},
};
/// The name table of ErrorCode (found by argument-dependent lookup).
constexpr const auto& enum_names(ErrorCode) noexcept { return kErrorCodeNames; }

}  // namespace rcac
