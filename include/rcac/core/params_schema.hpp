// One description of each configurable Params struct of the core: every field's name, unit,
// bounds and a line of documentation, written once in a describe() function per struct, and
// generic walks over it (validation naming the full path of the rejected field, a visit of every
// field with its path). Readers and writers of parameter files, schema printers and tuners are
// built on the same walk (the quadcopter program's hyperparameter file is one), so a field's
// name, bounds and documentation are stated in one place.
//
// A describe() function calls, in a fixed order, on a visitor `v`:
//
//     v.field("sigma", p.sigma, Field{unit, bounds, doc})   a value (floating point, int, bool, an
//                                                           enumeration, an Eigen vector or matrix)
//     v.begin("n1") ... v.end()                             a group of fields (a nested struct, or
//                                                           fields the file format groups); begin()
//                                                           returns false to skip the group (then
//                                                           end() is not called)
//
// through the helpers schema::nested(v, name, struct) and schema::group(v, name, body). The
// describe() overloads live in the namespace of the struct they describe (rcac here,
// rcac::control and rcac::vehicle in those layers' params_schema.hpp), so the walks find them by
// argument-dependent lookup; each comes as one template taking the struct const or not.
//
// The names are the parameters' documented names (those configure() reports, and the quadcopter
// program's file uses): the deadzone maps are grouped as "n1", "n2", "n3" (the paper's 𝒩₁, 𝒩₂,
// 𝒩₃). Bounds are each field's own documented interval, nothing more: rules between fields (s2 >
// s1, min < max, lower <= upper, a filter not all zero, P0 symmetric positive definite) and the
// precision-dependent magnitude limits stay in configure(), which remains the authority on what a
// component accepts. validate() checks every field of a struct against its bounds whether or not
// the part it belongs to is selected (a deadzone of another kind, a protection switched off).
//
// No heap, no exceptions, no std::string: the path of a rejected field is built in a fixed-size
// buffer (Path<N>). Not needed on the flight path; compiles for Cortex-M with -fno-exceptions.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <utility>

#include "rcac/core/biquad.hpp"
#include "rcac/core/deadzone.hpp"
#include "rcac/core/enum_names.hpp"
#include "rcac/core/error.hpp"
#include "rcac/core/gain_compression.hpp"
#include "rcac/core/noise_floor.hpp"
#include "rcac/core/normalization.hpp"
#include "rcac/core/protection.hpp"
#include "rcac/core/regressor.hpp"
#include "rcac/core/updater_types.hpp"

namespace rcac::schema {

/// The interval a field's value (each entry, for a vector or matrix) must lie in. The ends may be
/// infinite; an infinite end that is closed admits that infinity (a covariance bound "max" of
/// +inf means none), an open one does not. NaN never lies in it. `message` is what validate()
/// reports when a value does not (a static literal, e.g. "must be > 0").
struct Bounds {
  double min = -std::numeric_limits<double>::infinity();  ///< the lower end (-inf: none)
  bool min_open = true;                                   ///< the lower end itself is excluded
  double max = std::numeric_limits<double>::infinity();   ///< the upper end (+inf: none)
  bool max_open = true;                                   ///< the upper end itself is excluded
  const char* message = "must be finite";                 ///< what validate() reports outside
  ErrorCode code = ErrorCode::non_finite;                 ///< the code validate() reports outside

  /// x lies in the interval.
  constexpr bool contains(double x) const noexcept {
    if (!(x <= x)) return false;  // NaN (written without == so that -Wfloat-equal stays quiet)
    const bool above = min_open ? x > min : x >= min;
    const bool below = max_open ? x < max : x <= max;
    return above && below;
  }
  /// The lower end is -inf and admitted (a value may be -inf).
  constexpr bool admits_minus_infinity() const noexcept {
    return !min_open && min < -std::numeric_limits<double>::max();
  }
  /// The upper end is +inf and admitted.
  constexpr bool admits_plus_infinity() const noexcept {
    return !max_open && max > std::numeric_limits<double>::max();
  }
};

/// +inf, for the ends of Bounds.
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Any finite value.
constexpr Bounds finite() noexcept { return Bounds{}; }
/// (0, +inf): finite and > 0.
constexpr Bounds positive() noexcept {
  return Bounds{0.0, true, kInf, true, "must be > 0", ErrorCode::not_positive};
}
/// [0, +inf): finite and >= 0.
constexpr Bounds nonnegative() noexcept {
  return Bounds{0.0, false, kInf, true, "must be >= 0", ErrorCode::negative};
}
/// (0, +inf]: > 0, +inf admitted (no bound).
constexpr Bounds positive_or_infinite() noexcept {
  return Bounds{0.0, true, kInf, false, "must be > 0", ErrorCode::not_positive};
}
/// Any interval, with its own message (ErrorCode::out_of_range).
constexpr Bounds interval(double min, bool min_open, double max, bool max_open, const char* message) noexcept {
  return Bounds{min, min_open, max, max_open, message, ErrorCode::out_of_range};
}

/// What a matrix field is besides its entries.
enum class Shape : unsigned char {
  plain,      ///< entries only (a vector, or a matrix of independent entries)
  spd,        ///< symmetric positive definite (checked by configure()); c·I is written as c
};

/// Where a field of an augmentation goes in the PX4 parameter set of the adaptive autopilot (the
/// `MPC_RCAC_*` parameters the quadcopter program exports, docs/tuning.md "PX4 parameters"), if
/// anywhere. That set keeps most values once per loop (`MPC_RCAC_POS_RZ` ... `MPC_RCAC_RAT_RZ`,
/// taken from the loop's first axis) and the deadzone once per vehicle (`MPC_RCAC_DZ_K`, taken from
/// the rate loop's pitch axis, the only one that may have a deadzone). A '#' in a name stands for
/// the entry's index plus `first_index` (vectors); a P0 of shape spd is written as its c of c·I.
struct Px4Name {
  const char* loop = nullptr;     ///< the per-loop parameter's suffix (`MPC_RCAC_<LOOP>_` + it); nullptr: none
  const char* vehicle = nullptr;  ///< the per-vehicle parameter's suffix (`MPC_RCAC_` + it); nullptr: none
  unsigned char order = 0;        ///< the per-loop parameter's place in its loop's block (ties: by entry index)
  unsigned char first_index = 0;  ///< the number '#' stands for at entry 0
};

/// A per-loop PX4 parameter `MPC_RCAC_<LOOP>_<suffix>` at place `order` of its loop's block.
constexpr Px4Name px4_loop(const char* suffix, unsigned char order, unsigned char first_index = 0) noexcept {
  return Px4Name{suffix, nullptr, order, first_index};
}
/// A per-vehicle PX4 parameter `MPC_RCAC_<suffix>` (from the rate loop's pitch axis).
constexpr Px4Name px4_vehicle(const char* suffix) noexcept { return Px4Name{nullptr, suffix, 0, 0}; }

/// The description of one field.
struct Field {
  const char* unit;   ///< "" for a dimensionless value, else its unit ("s", "Hz", "rad/s", ...)
  Bounds bounds;      ///< each entry's interval (unused for bool and enumerations)
  const char* doc;    ///< one line
  Shape shape = Shape::plain;  ///< what a matrix-valued field may hold (Shape)
  Px4Name px4{};      ///< its PX4 parameter, if any (Px4Name)
};

// ---------------------------------------------------------------------------------------------
// Helpers for describe() functions.

/// A group `name` holding what `body()` describes.
template <class V, class F>
constexpr void group(V& v, const char* name, F&& body) {
  if (v.begin(name)) {
    body();
    v.end();
  }
}

/// A group `name` holding the fields of the struct `p` (its describe()).
template <class V, class P>
constexpr void nested(V& v, const char* name, P& p) {
  if (v.begin(name)) {
    describe(v, p);
    v.end();
  }
}

/// True when P (const or not) is Owner's nested Params type.
template <class P, class Owner>
inline constexpr bool is_params_of = std::is_same<std::remove_const_t<P>, typename Owner::Params>::value;

/// The scalar type of a member, without const.
template <class T>
using member_t = std::remove_cv_t<std::remove_reference_t<T>>;

// ---------------------------------------------------------------------------------------------
// Traits of field types.

/// True for an Eigen matrix or vector type (a field of entries).
template <class T, class = void>
struct is_eigen : std::false_type {};
/// An Eigen matrix or vector type: it has a Scalar and a compile-time row count.
template <class T>
struct is_eigen<T, std::void_t<typename T::Scalar, decltype(T::RowsAtCompileTime)>> : std::true_type {};

/// A field's value type: "number", "integer", "boolean", "enum", "vector" or "matrix" (a field of
/// shape spd, or of more than one column).
template <class T>
constexpr const char* type_name(const Field& f) noexcept {
  using U = std::remove_const_t<T>;
  if constexpr (std::is_same<U, bool>::value) {
    return "boolean";
  } else if constexpr (std::is_enum<U>::value) {
    return "enum";
  } else if constexpr (std::is_integral<U>::value) {
    return "integer";
  } else if constexpr (std::is_floating_point<U>::value) {
    return "number";
  } else {
    static_assert(is_eigen<U>::value, "a field is a number, integer, boolean, enumeration or Eigen matrix");
    return f.shape == Shape::spd || U::ColsAtCompileTime != 1 ? "matrix" : "vector";
  }
}

// ---------------------------------------------------------------------------------------------
// Paths.

/// A dotted path ("rate.pitch.protection.sigma_mod.sigma", entries as "[i]") in a fixed buffer of N
/// characters. A path that does not fit is cut at N - 1 characters and marked truncated().
template <std::size_t N>
class Path {
  static_assert(N >= 2, "room for one character and the terminator");

 public:
  /// The empty path.
  constexpr Path() noexcept : text_{} {}
  /// The path `root` (nullptr: empty).
  constexpr explicit Path(const char* root) noexcept : text_{} { append(root); }

  /// Appends ".name" (or "name" at the start).
  constexpr void push(const char* name) noexcept {
    if (length_ > 0) put('.');
    append(name);
  }
  /// Appends "[i]".
  constexpr void push_index(std::size_t i) noexcept {
    put('[');
    char digits[24] = {};
    std::size_t n = 0;
    do {
      digits[n++] = static_cast<char>('0' + i % 10);
      i /= 10;
    } while (i > 0 && n < sizeof digits);
    while (n > 0) put(digits[--n]);
    put(']');
  }
  /// Cuts the path back to `length` characters (a length() taken before a push).
  constexpr void truncate(std::size_t length) noexcept {
    if (length < length_) {
      length_ = length;
      text_[length_] = '\0';
      truncated_ = false;
    }
  }
  /// The number of characters.
  constexpr std::size_t length() const noexcept { return length_; }
  /// The path, NUL-terminated.
  constexpr const char* c_str() const noexcept { return text_; }
  /// A push did not fit: the path was cut.
  constexpr bool truncated() const noexcept { return truncated_; }
  /// No character.
  constexpr bool empty() const noexcept { return length_ == 0; }

 private:
  constexpr void append(const char* s) noexcept {
    if (s == nullptr) return;
    for (std::size_t i = 0; s[i] != '\0'; ++i) put(s[i]);
  }
  constexpr void put(char c) noexcept {
    if (length_ + 1 < N) {
      text_[length_++] = c;
      text_[length_] = '\0';
    } else {
      truncated_ = true;
    }
  }
  char text_[N];
  std::size_t length_ = 0;
  bool truncated_ = false;
};

/// A visitor adapter that keeps the path of what it visits: calls f(path, name, value, field) for
/// every field, path being the field's full path (Path<N>).
template <std::size_t N, class F>
class PathVisitor {
 public:
  /// Calls `f`; every path starts with `root`.
  constexpr PathVisitor(F& f, const char* root) noexcept : f_(f), path_(root) {}
  /// Enters the group `name` (always: returns true).
  constexpr bool begin(const char* name) noexcept {
    if (depth_ < kMaxDepth) saved_[depth_] = path_.length();
    ++depth_;
    path_.push(name);
    return true;
  }
  /// Leaves the group entered last.
  constexpr void end() noexcept {
    --depth_;
    if (depth_ < kMaxDepth) path_.truncate(saved_[depth_]);
  }
  /// Calls f(path, name, value, info) with the field's full path.
  template <class T>
  constexpr void field(const char* name, T& value, const Field& info) {
    const std::size_t before = path_.length();
    path_.push(name);
    f_(path_, name, value, info);
    path_.truncate(before);
  }

 private:
  static constexpr std::size_t kMaxDepth = 16;
  F& f_;
  Path<N> path_;
  std::size_t saved_[kMaxDepth] = {};
  std::size_t depth_ = 0;
};

/// Calls f(path, name, value, field) for every field of `p` in the order describe() gives them;
/// each path starts with `root` ("" or nullptr: none). `p` may be const.
template <std::size_t N = 128, class P, class F>
constexpr void for_each_field(P& p, F&& f, const char* root = nullptr) {
  PathVisitor<N, std::remove_reference_t<F>> v(f, root);
  describe(v, p);
}

// ---------------------------------------------------------------------------------------------
// Validation.

/// A field validate() rejected: the error (code, the field's name as `parameter`, the bound's
/// message) and the field's full path. Empty (converts to false) when every field lay in bounds.
template <std::size_t N>
struct Invalid {
  ConfigError error{};  ///< code, the field's name as `parameter`, the bound's message
  Path<N> path{};       ///< the field's full path
  /// True when a field was rejected.
  constexpr explicit operator bool() const noexcept { return static_cast<bool>(error); }
};

namespace detail {

/// The error of value x against field f's bounds (empty when it lies in them).
constexpr ConfigError check_value(double x, const char* name, const Field& f) noexcept {
  if (f.bounds.contains(x)) return config_ok();
  if (!(x <= x)) return config_error(ErrorCode::non_finite, name, "must not be NaN");
  const bool infinite = x > std::numeric_limits<double>::max() || x < -std::numeric_limits<double>::max();
  if (infinite && f.bounds.code != ErrorCode::non_finite && !f.bounds.admits_minus_infinity() &&
      !f.bounds.admits_plus_infinity())
    return config_error(ErrorCode::non_finite, name, "must be finite");
  return config_error(f.bounds.code, name, f.bounds.message);
}

template <std::size_t N>
struct Checker {
  Invalid<N>* out;
  template <class T>
  constexpr void operator()(const Path<N>& path, const char* name, const T& value, const Field& f) {
    if (*out) return;  // the first rejected field is reported
    using U = std::remove_const_t<T>;
    if constexpr (std::is_same<U, bool>::value) {
      static_cast<void>(value);
    } else if constexpr (std::is_enum<U>::value) {
      U copy = value;
      if (!from_string(to_string(value), copy))
        reject(path, config_error(ErrorCode::out_of_range, name, "is not one of its enumeration's values"));
    } else if constexpr (std::is_arithmetic<U>::value) {
      if (auto e = check_value(static_cast<double>(value), name, f)) reject(path, e);
    } else {
      for (Eigen::Index r = 0; r < value.rows(); ++r)
        for (Eigen::Index c = 0; c < value.cols(); ++c) {
          if (auto e = check_value(static_cast<double>(value(r, c)), name, f)) {
            Path<N> at = path;
            at.push_index(static_cast<std::size_t>(r));
            if (value.cols() != 1) at.push_index(static_cast<std::size_t>(c));
            out->error = e;
            out->path = at;
            return;
          }
        }
    }
  }
  constexpr void reject(const Path<N>& path, const ConfigError& e) {
    out->error = e;
    out->path = path;
  }
};

}  // namespace detail

/// Checks every field of `p` against its bounds (and each enumeration against its table), in the
/// order of its description; returns the first rejected field with its full path (prefixed by
/// `root`, e.g. "rate.pitch"), or an empty Invalid. Entries of vectors are named "[i]", of matrices
/// "[r][c]".
template <std::size_t N = 128, class P>
constexpr Invalid<N> validate(const P& p, const char* root = nullptr) noexcept {
  Invalid<N> result{};
  detail::Checker<N> checker{&result};
  for_each_field<N>(p, checker, root);
  return result;
}

}  // namespace rcac::schema

namespace rcac {

// ---------------------------------------------------------------------------------------------
// The core's descriptions. Each takes its Params const or not (the walks that read and those that
// write share them).

namespace detail {
template <class C>
struct is_rcac_config : std::false_type {};
template <class S, int NTheta, int NF>
struct is_rcac_config<RcacConfig<S, NTheta, NF>> : std::true_type {};
}  // namespace detail

/// The updater (RcacConfig, one control).
template <class V, class P, std::enable_if_t<detail::is_rcac_config<std::remove_const_t<P>>::value, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("p0", p.p0, Field{"", schema::finite(), "P0, the initial covariance (inverse regularisation): symmetric positive definite", schema::Shape::spd, schema::px4_loop("P0", 1)});
  v.field("theta0", p.theta0, Field{"", schema::finite(), "theta0, the initial gains and the regularisation centre", schema::Shape::plain, schema::px4_loop("TH#", 2)});
  v.field("rz", p.rz, Field{"", schema::positive(), "R_z, weight of the retrospective performance", schema::Shape::plain, schema::px4_loop("RZ", 3)});
  v.field("ru", p.ru, Field{"", schema::nonnegative(), "R_u, weight of the control (0: the one-row form)", schema::Shape::plain, schema::px4_loop("RU", 4)});
  v.field("lambda", p.lambda, Field{"", schema::interval(0.5, false, 1.0, false, "must lie in [0.5, 1]"), "forgetting factor", schema::Shape::plain, schema::px4_loop("LAM", 5)});
  v.field("filter", p.filter, Field{"", schema::finite(), "N_1 ... N_nf of the target filter G_f(q) = sum N_i q^-i; at least one nonzero, its sign the plant's", schema::Shape::plain, schema::px4_loop("N#", 6, 1)});
  v.field("warmup", p.warmup, Field{"steps", schema::nonnegative(), "steps without update after a (re)start", schema::Shape::plain, schema::px4_loop("WUP", 7)});
}

namespace detail {
/// True when P is the Params of PidRegressor<S, K, FF> for some kind K and feedforward flag FF.
template <class P, class S = schema::member_t<decltype(std::declval<P&>().dt)>>
inline constexpr bool is_pid_params =
    schema::is_params_of<P, PidRegressor<S, RegressorKind::P, false>> ||
    schema::is_params_of<P, PidRegressor<S, RegressorKind::PI, false>> ||
    schema::is_params_of<P, PidRegressor<S, RegressorKind::PD, false>> ||
    schema::is_params_of<P, PidRegressor<S, RegressorKind::PID, false>> ||
    schema::is_params_of<P, PidRegressor<S, RegressorKind::P, true>> ||
    schema::is_params_of<P, PidRegressor<S, RegressorKind::PI, true>> ||
    schema::is_params_of<P, PidRegressor<S, RegressorKind::PD, true>> ||
    schema::is_params_of<P, PidRegressor<S, RegressorKind::PID, true>>;
}  // namespace detail

/// The PID regressor (`PidRegressor<…>::Params`, any kind).
template <class V, class P, std::enable_if_t<detail::is_pid_params<P>, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("dt", p.dt, Field{"s", schema::positive(), "the loop's sample period"});
  v.field("integrator_limit", p.integrator_limit, Field{"units of e s", schema::positive(), "gamma_max: the integrator entry is clamped to +-gamma_max", schema::Shape::plain, schema::px4_loop("IMX", 8)});
}

/// 𝒩₁ (`HardDeadzone<…>::Params`).
template <class V, class P, std::enable_if_t<schema::is_params_of<P, HardDeadzone<schema::member_t<decltype(std::declval<P&>().s)>>>, int> = 0>
constexpr void describe(V& v, P& p) {
  v.field("s", p.s, schema::Field{"units of e", schema::positive(), "half-width of the zero band", schema::Shape::plain, schema::px4_vehicle("DZ1_S")});
}

/// 𝒩₂ (`CubicDeadzone<…>::Params`).
template <class V, class P, std::enable_if_t<schema::is_params_of<P, CubicDeadzone<schema::member_t<decltype(std::declval<P&>().s1)>>>, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("s1", p.s1, Field{"units of e", schema::positive(), "half-width of the zero band", schema::Shape::plain, schema::px4_vehicle("DZ2_S1")});
  v.field("a", p.a, Field{"1/units of e^2", schema::positive(), "curvature of the transition (its width is 1/sqrt(3a))", schema::Shape::plain, schema::px4_vehicle("DZ2_A")});
}

/// 𝒩₃ (`SmoothDeadzone<…>::Params`).
template <class V, class P, std::enable_if_t<schema::is_params_of<P, SmoothDeadzone<schema::member_t<decltype(std::declval<P&>().s1)>>>, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("s1", p.s1, Field{"units of e", schema::positive(), "half-width of the zero band", schema::Shape::plain, schema::px4_vehicle("DZ3_S1")});
  v.field("s2", p.s2, Field{"units of e", schema::finite(), "end of the transition, > s1", schema::Shape::plain, schema::px4_vehicle("DZ3_S2")});
}

/// The run-time deadzone (`Deadzone<…>::Params`): the kind and each map's parameters, grouped by the
/// paper's names of the maps.
template <class V, class P, std::enable_if_t<schema::is_params_of<P, Deadzone<schema::member_t<decltype(std::declval<P&>().hard.s)>>>, int> = 0>
constexpr void describe(V& v, P& p) {
  v.field("kind", p.kind, schema::Field{"", schema::finite(), "which map is applied: none, hard (n1), cubic (n2) or smooth (n3)"});
  schema::nested(v, "n1", p.hard);
  schema::nested(v, "n2", p.cubic);
  schema::nested(v, "n3", p.smooth);
}

/// mu and nu of a normalisation (NormalizationParams, or the mu, nu of `Normalization<…>::Params`).
template <class V, class P>
constexpr void describe_mu_nu(V& v, P& p) {
  using schema::Field;
  v.field("mu", p.mu, Field{"", schema::positive(), "the bound: |g(z)| < mu", schema::Shape::plain, schema::px4_loop("NMU", 10)});
  v.field("nu", p.nu, Field{"", schema::positive(), "the slope at 0: g'(0) = nu", schema::Shape::plain, schema::px4_loop("NNU", 11)});
}
/// The normalisation's mu and nu (NormalizationParams).
template <class V, class S>
constexpr void describe(V& v, NormalizationParams<S>& p) { describe_mu_nu(v, p); }
/// The same, read-only.
template <class V, class S>
constexpr void describe(V& v, const NormalizationParams<S>& p) { describe_mu_nu(v, p); }

/// The run-time normalisation (`Normalization<…>::Params`).
template <class V, class P, std::enable_if_t<schema::is_params_of<P, Normalization<schema::member_t<decltype(std::declval<P&>().mu)>>>, int> = 0>
constexpr void describe(V& v, P& p) {
  v.field("kind", p.kind, schema::Field{"", schema::finite(), "the saturating map g of the cost: none, rational, arctangent, algebraic, tanh or erf", schema::Shape::plain, schema::px4_loop("NRM", 9)});
  describe_mu_nu(v, p);
}

/// sigma-modification (`Leakage<…>::Params`).
template <class V, class P, std::enable_if_t<schema::is_params_of<P, Leakage<schema::member_t<decltype(std::declval<P&>().sigma)>>>, int> = 0>
constexpr void describe(V& v, P& p) {
  v.field("sigma", p.sigma, schema::Field{"", schema::interval(0.0, true, 1.0, false, "must lie in (0, 1] (larger overshoots theta0)"), "fraction of theta - theta0 removed per updating step", schema::Shape::plain, schema::px4_loop("SMS", 13)});
}

/// e-modification (`EModification<…>::Params`).
template <class V, class P, std::enable_if_t<schema::is_params_of<P, EModification<schema::member_t<decltype(std::declval<P&>().sigma)>>>, int> = 0>
constexpr void describe(V& v, P& p) {
  v.field("sigma", p.sigma, schema::Field{"1/units of z", schema::positive(), "leak per unit |z| per updating step", schema::Shape::plain, schema::px4_loop("EMS", 15)});
}

namespace detail {
template <class P, class Vec = schema::member_t<decltype(std::declval<P&>().lower)>>
inline constexpr bool is_box_params =
    schema::is_params_of<P, BoxProjection<typename Vec::Scalar, Vec::RowsAtCompileTime>>;
template <class P, class Vec = schema::member_t<decltype(std::declval<P&>().center)>>
inline constexpr bool is_ellipsoid_params =
    schema::is_params_of<P, EllipsoidProjection<typename Vec::Scalar, Vec::RowsAtCompileTime>>;
}  // namespace detail

/// Box projection (`BoxProjection<…>::Params`).
template <class V, class P, std::enable_if_t<detail::is_box_params<P>, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("lower", p.lower, Field{"units of theta", schema::interval(-schema::kInf, false, schema::kInf, true, "must be < +inf"), "per-gain lower bound (-inf: none)", schema::Shape::plain, schema::px4_loop("PL#", 17)});
  v.field("upper", p.upper, Field{"units of theta", schema::interval(-schema::kInf, true, schema::kInf, false, "must be > -inf"), "per-gain upper bound, >= lower (+inf: none)", schema::Shape::plain, schema::px4_loop("PU#", 17)});
}

/// Ellipsoid projection (`EllipsoidProjection<…>::Params`).
template <class V, class P, std::enable_if_t<detail::is_ellipsoid_params<P>, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("center", p.center, Field{"units of theta", schema::finite(), "c, the centre"});
  v.field("weights", p.weights, Field{"", schema::positive(), "the diagonal of W"});
  v.field("radius", p.radius, Field{"", schema::positive_or_infinite(), "r: (theta - c)' W (theta - c) <= r^2 (+inf: none)"});
}

/// Covariance bound (`CovarianceBound<…>::Params`).
template <class V, class P, std::enable_if_t<schema::is_params_of<P, CovarianceBound<schema::member_t<decltype(std::declval<P&>().max)>>>, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("max", p.max, Field{"", schema::positive_or_infinite(), "upper bound on m(P) (+inf: none)", schema::Shape::plain, schema::px4_loop("CBX", 19)});
  v.field("min", p.min, Field{"", schema::nonnegative(), "floor on m(P), < max (0: none)", schema::Shape::plain, schema::px4_loop("CBN", 20)});
  v.field("measure", p.measure, Field{"", schema::finite(), "m(P): trace or max_diagonal", schema::Shape::plain, schema::px4_loop("CBM", 21)});
  v.field("action", p.action, Field{"", schema::finite(), "when m(P) > max: rescale P, or reset it to P0", schema::Shape::plain, schema::px4_loop("CBA", 22)});
}

namespace detail {
template <class P, class S = schema::member_t<decltype(std::declval<P&>().sample_rate_hz)>>
inline constexpr bool is_biquad_params =
    schema::is_params_of<P, Biquad<S, 1>> || schema::is_params_of<P, Biquad<S, 3>>;
}  // namespace detail

/// A biquad (`Biquad<…, 1 or 3 channels>::Params`).
template <class V, class P, std::enable_if_t<detail::is_biquad_params<P>, int> = 0>
constexpr void describe(V& v, P& p) {
  using schema::Field;
  v.field("kind", p.kind, Field{"", schema::finite(), "pass, lowpass or notch"});
  v.field("sample_rate_hz", p.sample_rate_hz, Field{"Hz", schema::positive(), "f_s"});
  v.field("frequency_hz", p.frequency_hz, Field{"Hz", schema::nonnegative(), "low-pass cutoff or notch centre, < f_s/2 (0: off)"});
  v.field("bandwidth_hz", p.bandwidth_hz, Field{"Hz", schema::positive(), "notch -3 dB width, < f_s/2"});
}

/// The fields of a gain compression (GainCompressionParams).
template <class V, class P>
constexpr void describe_gain_compression(V& v, P& p) {
  using schema::Field;
  const schema::Bounds pos = schema::positive(), nonneg = schema::nonnegative();
  v.field("gain_min", p.gain_min, Field{"", schema::interval(0.0, true, 1.0, false, "must lie in (0, 1]"), "k_min, the lowest gain (PX4 FW_GC_GAIN_MIN)"});
  v.field("highpass_hz", p.highpass_hz, Field{"Hz", pos, "cut-off of the high-pass of the output, below half the rate 1/dt (PX4: 10)"});
  v.field("lowpass_hz", p.lowpass_hz, Field{"Hz", pos, "cut-off of the low-pass of its square, below half the rate 1/dt (PX4: 5)"});
  v.field("damping_gain", p.damping_gain, Field{"1/s", nonneg, "G: pull of the output's high-frequency power on k (PX4: 200)"});
  v.field("leakage", p.leakage, Field{"1/s", nonneg, "L: return of k toward 1, at most 1/dt (PX4: 0.1)"});
  v.field("dt", p.dt, Field{"s", pos, "the period of update()"});
}
/// Gain compression (GainCompressionParams).
template <class V, class S>
constexpr void describe(V& v, GainCompressionParams<S>& p) { describe_gain_compression(v, p); }
/// The same, read-only.
template <class V, class S>
constexpr void describe(V& v, const GainCompressionParams<S>& p) { describe_gain_compression(v, p); }

/// The fields of a noise-floor estimator (NoiseFloorParams).
template <class V, class P>
constexpr void describe_noise_floor(V& v, P& p) {
  using schema::Field;
  const schema::Bounds pos = schema::positive(), nonneg = schema::nonnegative();
  v.field("c", p.c, Field{"", pos, "width = c times the estimated standard deviation of the error"});
  v.field("width_min", p.width_min, Field{"units of e", pos, "lower bound of the width"});
  v.field("width_max", p.width_max, Field{"units of e", pos, "upper bound of the width, >= width_min"});
  v.field("initial_width", p.initial_width, Field{"units of e", pos, "the width until blocks_needed blocks are in, in [width_min, width_max]"});
  v.field("quiet_setpoint", p.quiet_setpoint, Field{"units of r", schema::interval(0.0, false, schema::kInf, false, "must be >= 0"), "|set-point| above it: a manoeuvre, no update (+inf: always quiet)"});
  v.field("block_samples", p.block_samples, Field{"samples", schema::interval(1.0, false, schema::kInf, true, "must be >= 1"), "quiet samples averaged into one block mean of |e|"});
  v.field("hold_samples", p.hold_samples, Field{"samples", nonneg, "samples skipped after a manoeuvre"});
  v.field("blocks_needed", p.blocks_needed, Field{"blocks", schema::interval(1.0, false, schema::kInf, true, "must be >= 1"), "block means before the estimate sets the width, at most the estimator's Blocks"});
}
/// A noise-floor estimator (NoiseFloorParams).
template <class V, class S>
constexpr void describe(V& v, NoiseFloorParams<S>& p) { describe_noise_floor(v, p); }
/// The same, read-only.
template <class V, class S>
constexpr void describe(V& v, const NoiseFloorParams<S>& p) { describe_noise_floor(v, p); }

}  // namespace rcac
