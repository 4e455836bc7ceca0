// Faults the experiment can switch on (docs/quadcopter.md "Faults"):
//   * rotor fault: from start_time on, rotor `rotor` is capped at beta * max thrust (the
//     normalised command is limited to beta before the plant, so with the lag the thrust decays
//     to the cap with the motor's down time constant);
//   * sensor dropout: during [start_time, end_time) every numeric field of the estimate is NaN
//     (the `landed` flag, a bool, is passed through). The autopilot must ride this out.
#pragma once

#include <limits>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"
#include "rcac/vehicle/types.hpp"

namespace rcac::vehicle {

struct RotorFault {
  int rotor = -1;           ///< 0..3 (plant numbering), -1 = no fault
  double beta = 1.0;        ///< cap as a fraction of max thrust, in [0, 1]
  double start_time = 0.0;  ///< s
};

struct SensorDropout {
  double start_time = 0.0;  ///< s, inclusive
  double end_time = 0.0;    ///< s, exclusive; start_time == end_time: no dropout
};

struct FaultParams {
  RotorFault rotor_fault;
  SensorDropout dropout;
};

inline ConfigError validate(const FaultParams& p) noexcept {
  const RotorFault& r = p.rotor_fault;
  if (r.rotor < -1 || r.rotor > 3)
    return config_error(ErrorCode::out_of_range, "rotor_fault.rotor", "must be -1 (none) or 0..3");
  if (!all_finite(r.beta))
    return config_error(ErrorCode::non_finite, "rotor_fault.beta", "must be finite");
  if (!(r.beta >= 0.0 && r.beta <= 1.0))
    return config_error(ErrorCode::out_of_range, "rotor_fault.beta", "must be in [0, 1]");
  if (!all_finite(r.start_time))
    return config_error(ErrorCode::non_finite, "rotor_fault.start_time", "must be finite");
  if (!all_finite(p.dropout.start_time))
    return config_error(ErrorCode::non_finite, "dropout.start_time", "must be finite");
  if (!all_finite(p.dropout.end_time))
    return config_error(ErrorCode::non_finite, "dropout.end_time", "must be finite");
  if (p.dropout.end_time < p.dropout.start_time)
    return config_error(ErrorCode::inconsistent, "dropout.end_time", "must be >= start_time");
  return config_ok();
}

class Faults {
 public:
  /// Validates and adopts `params` (default: no faults).
  ConfigError configure(const FaultParams& params) noexcept {
    if (auto e = validate(params)) return e;
    p_ = params;
    return config_ok();
  }
  const FaultParams& params() const noexcept { return p_; }

  bool rotor_fault_active(double t) const noexcept {
    return p_.rotor_fault.rotor >= 0 && t >= p_.rotor_fault.start_time;
  }
  bool dropout_active(double t) const noexcept {
    return t >= p_.dropout.start_time && t < p_.dropout.end_time;
  }

  /// The command the faulty vehicle executes at time t. A NaN entry stays NaN (the plant cuts
  /// that motor), so the fault never hides an invalid command.
  RotorCommand<double> apply(const RotorCommand<double>& u, double t) const noexcept {
    RotorCommand<double> out = u;
    if (rotor_fault_active(t)) {
      double& c = out[p_.rotor_fault.rotor];
      if (c > p_.rotor_fault.beta) c = p_.rotor_fault.beta;
    }
    return out;
  }

  /// The estimate the autopilot receives at time t.
  void apply(Estimate<double>& e, double t) const noexcept {
    if (!dropout_active(t)) return;
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    e.position.setConstant(nan);
    e.velocity.setConstant(nan);
    e.acceleration.setConstant(nan);
    e.attitude.coeffs().setConstant(nan);
    e.rates.setConstant(nan);
  }

 private:
  FaultParams p_;
};

}  // namespace rcac::vehicle
