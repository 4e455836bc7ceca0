// An on-line estimate of the noise floor of a loop's error, and the deadzone width it sets
// (docs/algorithm.md §6.7).
//
// A deadzone's width is meant to cover the error the sensor noise alone makes; set once as 3σ of
// the gyro noise it is too narrow when the noise is larger than assumed and too wide when it is
// smaller. NoiseFloor measures the floor while flying, from the error e the deadzone sees:
//
//   - only while the loop is quiet: |r| ≤ quiet_setpoint for the set-point r the caller passes,
//     and hold_samples samples after it last was not (a manoeuvre's transient is not noise);
//   - in blocks of block_samples quiet samples: m_j = mean |e| over block j;
//   - over the last Blocks blocks: the median of the m_j. One block holding an outlier (a gust, a
//     glitch) moves its m_j but not the median;
//   - σ̂ = √(π/2) · median(m_j): for Gaussian e of standard deviation σ, E|e| = σ √(2/π), so σ̂
//     estimates σ (the error's own σ, after the filters the loop's gyro goes through);
//   - width = clamp(c · σ̂, width_min, width_max); before `blocks_needed` blocks are in,
//     initial_width.
//
// A non-finite e or r leaves the state exactly as it was. Fixed size (Blocks block means), no
// heap; a sample costs an abs, an add and a few compares, and a completed block an insertion sort
// of Blocks values (once every block_samples samples).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"

namespace rcac {

/// The parameters of NoiseFloor.
template <class Scalar>
struct NoiseFloorParams {
  Scalar c = Scalar(3);                ///< width = c σ̂, > 0
  Scalar width_min = Scalar(0.005);    ///< lower bound of the width, > 0 (units of e)
  Scalar width_max = Scalar(0.5);      ///< upper bound, >= width_min
  Scalar initial_width = Scalar(0.02); ///< the width until blocks_needed blocks are in, in [min, max]
  Scalar quiet_setpoint = Scalar(0.3); ///< |r| above it: not quiet (units of r; +inf: always quiet)
  std::int32_t block_samples = 64;     ///< quiet samples per block, >= 1
  std::int32_t hold_samples = 64;      ///< samples skipped after the set-point was last not quiet, >= 0
  std::int32_t blocks_needed = 5;      ///< blocks before the estimate is used, 1 .. Blocks
};

/// The noise floor of one error signal over the last Blocks blocks (see the file's comment).
template <class Scalar, int Blocks = 15>
class NoiseFloor {
  static_assert(Blocks >= 1 && Blocks <= 255, "Blocks in 1 .. 255");
  static constexpr std::size_t kBlocks = static_cast<std::size_t>(Blocks);

 public:
  using scalar_type = Scalar;                  ///< float or double
  using Params = NoiseFloorParams<Scalar>;     ///< what configure() accepts

  /// Configured with the default Params.
  NoiseFloor() noexcept { static_cast<void>(configure(Params{})); }

  /// Every rule of Params; names the field that fails.
  static ConfigError validate(const Params& p) noexcept {
    if (auto e = check_positive(p.c, "c")) return e;
    if (auto e = check_positive(p.width_min, "width_min")) return e;
    if (auto e = check_finite(p.width_max, "width_max")) return e;
    if (!(p.width_max >= p.width_min))
      return config_error(ErrorCode::inconsistent, "width_max", "must be >= width_min");
    if (auto e = check_finite(p.initial_width, "initial_width")) return e;
    if (!(p.initial_width >= p.width_min && p.initial_width <= p.width_max))
      return config_error(ErrorCode::out_of_range, "initial_width", "must lie in [width_min, width_max]");
    if (std::isnan(p.quiet_setpoint) || !(p.quiet_setpoint >= Scalar(0)))
      return config_error(ErrorCode::negative, "quiet_setpoint", "must be >= 0 (+inf: always quiet)");
    if (p.block_samples < 1)
      return config_error(ErrorCode::not_positive, "block_samples", "must be >= 1");
    if (p.hold_samples < 0) return config_error(ErrorCode::negative, "hold_samples", "must be >= 0");
    if (p.blocks_needed < 1 || p.blocks_needed > Blocks)
      return config_error(ErrorCode::out_of_range, "blocks_needed", "must lie in 1 .. Blocks");
    return config_ok();
  }

  /// Validates, then takes p and resets; a rejected p changes nothing.
  ConfigError configure(const Params& p) noexcept {
    if (auto e = validate(p)) return e;
    params_ = p;
    inverse_block_ = Scalar(1) / Scalar(p.block_samples);
    reset();
    return config_ok();
  }

  /// No blocks, the width back to initial_width.
  void reset() noexcept {
    std::fill(means_, means_ + Blocks, Scalar(0));
    sum_ = Scalar(0);
    in_block_ = 0;
    hold_ = 0;
    count_ = 0;
    next_ = 0;
    sigma_ = Scalar(0);
    width_ = params_.initial_width;
  }

  /// One sample: the error e the deadzone sees and the loop's set-point r. Returns the width.
  Scalar update(Scalar e, Scalar r) noexcept {
    if (!all_finite(e) || !all_finite(r)) return width_;
    if (!(std::abs(r) <= params_.quiet_setpoint)) {
      // A manoeuvre: its block is dropped (it may hold part of the transient) and the next
      // hold_samples samples are skipped.
      hold_ = params_.hold_samples;
      sum_ = Scalar(0);
      in_block_ = 0;
      return width_;
    }
    if (hold_ > 0) {
      --hold_;
      return width_;
    }
    sum_ += std::abs(e);
    if (++in_block_ < params_.block_samples) return width_;
    push(sum_ * inverse_block_);
    sum_ = Scalar(0);
    in_block_ = 0;
    return width_;
  }

  /// The width to give the deadzone: c σ̂ within [width_min, width_max], or initial_width.
  Scalar width() const noexcept { return width_; }
  /// σ̂ = √(π/2) · the median of the block means of |e| (0 before blocks_needed blocks).
  Scalar sigma() const noexcept { return sigma_; }
  /// blocks_needed blocks are in: width() follows the estimate.
  bool ready() const noexcept { return count_ >= params_.blocks_needed; }
  /// Block means held (at most Blocks).
  int blocks() const noexcept { return count_; }
  /// The parameters of the last successful configure().
  const Params& params() const noexcept { return params_; }

 private:
  void push(Scalar m) noexcept {
    means_[static_cast<unsigned>(next_)] = m;
    next_ = next_ + 1 == Blocks ? 0 : next_ + 1;
    if (count_ < Blocks) ++count_;
    if (count_ < params_.blocks_needed) return;
    // The median of the count_ means held: an insertion sort of a copy (count_ <= Blocks).
    Scalar s[kBlocks];
    for (int i = 0; i < count_; ++i) {
      const Scalar x = means_[static_cast<unsigned>(i)];
      int j = i;
      for (; j > 0 && s[j - 1] > x; --j) s[j] = s[j - 1];
      s[j] = x;
    }
    const int h = count_ / 2;
    const Scalar median = count_ % 2 == 1 ? s[h] : Scalar(0.5) * (s[h - 1] + s[h]);
    sigma_ = Scalar(1.2533141373155003) * median;  // sqrt(pi / 2)
    width_ = std::min(std::max(params_.c * sigma_, params_.width_min), params_.width_max);
  }

  Params params_{};
  Scalar means_[kBlocks] = {};
  Scalar sum_ = Scalar(0);
  Scalar inverse_block_ = Scalar(1);
  Scalar sigma_ = Scalar(0);
  Scalar width_ = Scalar(0.02);
  std::int32_t in_block_ = 0;
  std::int32_t hold_ = 0;
  int count_ = 0;
  int next_ = 0;
};

}  // namespace rcac
