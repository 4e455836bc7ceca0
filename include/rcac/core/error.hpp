// Configuration errors: returned (never thrown) when a hyperparameter is rejected.
//
// Every configurable object of the library validates its parameters once, in configure(), and
// returns a ConfigError. An empty ConfigError (code == ErrorCode::ok) converts to false, so
//
//     if (auto err = updater.configure(cfg)) { report(err.parameter, err.message); }
//
// reads naturally. The strings are static: no allocation, usable with -fno-exceptions.
#pragma once

namespace rcac {

enum class ErrorCode {
  ok = 0,
  non_finite,          ///< a parameter is NaN or infinite
  not_positive,        ///< a parameter that must be > 0 is not
  negative,            ///< a parameter that must be >= 0 is not
  out_of_range,        ///< a parameter is outside its documented interval
  not_positive_definite,  ///< a matrix that must be symmetric positive definite is not
  all_zero,            ///< a vector that needs one nonzero entry has none
  inconsistent,        ///< parameters contradict each other (e.g. s2 <= s1)
};

struct ConfigError {
  ErrorCode code = ErrorCode::ok;
  const char* parameter = "";  ///< the name of the rejected parameter, as in the docs
  const char* message = "";    ///< what is wrong with it

  constexpr explicit operator bool() const noexcept { return code != ErrorCode::ok; }
  constexpr bool ok() const noexcept { return code == ErrorCode::ok; }
};

constexpr ConfigError config_ok() noexcept { return {}; }
constexpr ConfigError config_error(ErrorCode code, const char* parameter, const char* message) noexcept {
  return ConfigError{code, parameter, message};
}

/// Human-readable name of an error code.
constexpr const char* to_string(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::ok: return "ok";
    case ErrorCode::non_finite: return "non-finite";
    case ErrorCode::not_positive: return "not positive";
    case ErrorCode::negative: return "negative";
    case ErrorCode::out_of_range: return "out of range";
    case ErrorCode::not_positive_definite: return "not positive definite";
    case ErrorCode::all_zero: return "all zero";
    case ErrorCode::inconsistent: return "inconsistent";
  }
  return "unknown";
}

}  // namespace rcac
