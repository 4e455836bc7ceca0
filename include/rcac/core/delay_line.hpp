// DelayLine: a fixed transport delay of d samples (the class comment below).
#pragma once

#include <array>

#include "rcac/core/error.hpp"

namespace rcac {

/// A fixed latency of d samples: push(x_k) returns x_{k-d}. Models (or compensates in a
/// predictor) the transport delay between a controller's output and its effect — in a flight
/// stack the sensor -> controller -> mixer -> ESC chain (docs/signal_path.md §2).
///
/// Capacity is a template parameter (no heap); the delay d in [0, MaxDelay] is set at run time.
/// d = 0 passes the input through. Before d samples have been pushed the output is the fill value
/// given to configure() or reset() (the simulation fills it with the trim command). Pass the fill
/// explicitly for Eigen types: their T{} is uninitialised.
template <class T, int MaxDelay>
class DelayLine {
  static_assert(MaxDelay >= 0, "MaxDelay must be >= 0");

 public:
  using value_type = T;                      ///< the sample type
  static constexpr int max_delay = MaxDelay;  ///< the largest d configure() accepts

  /// Sets d; on error (d outside [0, MaxDelay]) nothing changes. Resets to `fill`.
  ConfigError configure(int delay, const T& fill = T{}) noexcept {
    if (delay < 0) return config_error(ErrorCode::negative, "delay", "must be >= 0");
    if (delay > MaxDelay)
      return config_error(ErrorCode::out_of_range, "delay", "exceeds the line's capacity");
    delay_ = delay;
    reset(fill);
    return config_ok();
  }

  /// Every pending sample becomes `fill`.
  void reset(const T& fill = T{}) noexcept {
    for (auto& v : buffer_) v = fill;
    head_ = 0;
  }

  /// x_k in, x_{k-d} out.
  T push(const T& x) noexcept {
    if (delay_ == 0) return x;
    const T out = buffer_[static_cast<std::size_t>(head_)];
    buffer_[static_cast<std::size_t>(head_)] = x;
    head_ = head_ + 1 == delay_ ? 0 : head_ + 1;
    return out;
  }

  /// d, the configured delay in samples (0 until configure() succeeds).
  int delay() const noexcept { return delay_; }

 private:
  // One slot more than needed so that MaxDelay == 0 still has a valid array.
  std::array<T, static_cast<std::size_t>(MaxDelay) + 1> buffer_{};
  int delay_ = 0;
  int head_ = 0;
};

}  // namespace rcac
