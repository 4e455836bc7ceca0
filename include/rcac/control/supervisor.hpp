// Layer 2: the supervisor of a cascade's adaptation (docs/robustness.md "The supervisor").
//
// Adaptive augmentation is worth flying only if it is never much worse than the fixed gains it
// augments. The fixed-gain autopilot is the certified fallback (the Simplex idea: a verified
// controller that a monitor switches to when the experimental one cannot be trusted, Sha 2001;
// the same switching-to-a-safe-controller logic as supervisory and "safe" adaptive control,
// Morse 1996, Stefanovic and Safonov 2011). The supervisor does not judge the gains themselves;
// it acts on an alarm the cascade raises when the data the gains would learn from is not the
// vehicle's (a sensor that lies plausibly, a measurement distrusted for long):
//
//   nominal    adapting, adaptive share w = 1; every checkpoint_s each augmentation saves theta
//              and P (two slots, so the older one is between checkpoint_s and 2 checkpoint_s old)
//   alarm      on entry every augmentation restores its older saved state (what it had learned
//              before the fault began, as long as the alarm comes within checkpoint_s of the
//              fault) and suspends adaptation; w ramps to 0 in fade_out_s: the autopilot flies
//              its fixed gains
//   recovering after clear_s without alarm, w ramps back to 1 in fade_in_s (still suspended,
//              the restored gains return smoothly), then adaptation resumes: nominal.
//
// An alarm while recovering goes back to alarm without a second restore (nothing was learned in
// between). Repeated alarms back off: an alarm that comes within `backoff_s` of the last return
// to nominal doubles the clear time of the one before (up to 32 clear_s), so a fault that persists
// (a gyro lag that makes the adapted loop oscillate whenever its share returns) is flown on the
// fixed gains for longer and longer instead of oscillating once a second; the dwell time between
// switches grows, which is what keeps a switched system stable (Hespanha and Morse 1999).
// The rule costs, per tick, one test of the alarm and one counter; a checkpoint tick copies theta
// and P of every augmentation; a fade tick sets w on each.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "rcac/core/error.hpp"
#include "rcac/core/numeric.hpp"

namespace rcac::control {

template <class Scalar>
struct SupervisorParams {
  bool enabled = false;
  Scalar checkpoint_s = Scalar(0.5);  ///< period of the saved states, s, > 0
  Scalar fade_out_s = Scalar(0.05);   ///< w from 1 to 0 after an alarm, s, >= 0
  Scalar clear_s = Scalar(1);         ///< alarm-free time before w returns, s, >= 0
  Scalar fade_in_s = Scalar(1);       ///< w from 0 to 1, s, >= 0
  Scalar backoff_s = Scalar(10);      ///< an alarm within it after a resume doubles clear_s, >= 0
};

/// What the owner of the augmentations must do after update().
struct SupervisorAction {
  bool checkpoint = false;  ///< every augmentation: checkpoint()
  bool restore = false;     ///< every augmentation: restore_checkpoint(), then suspend(true)
  bool resume = false;      ///< every augmentation: suspend(false)
  bool share_changed = false;  ///< every augmentation: set_share(share())
};

template <class Scalar>
class AdaptationSupervisor {
 public:
  enum class State : std::uint8_t { nominal, alarm, recovering };

  /// Validates p and converts its times to ticks of period dt (s). Resets.
  ConfigError configure(const SupervisorParams<Scalar>& p, Scalar dt) noexcept {
    if (auto e = check_positive(dt, "dt")) return e;
    if (auto e = check_positive(p.checkpoint_s, "supervisor.checkpoint_s")) return e;
    if (auto e = check_nonnegative(p.fade_out_s, "supervisor.fade_out_s")) return e;
    if (auto e = check_nonnegative(p.clear_s, "supervisor.clear_s")) return e;
    if (auto e = check_nonnegative(p.fade_in_s, "supervisor.fade_in_s")) return e;
    if (auto e = check_nonnegative(p.backoff_s, "supervisor.backoff_s")) return e;
    params_ = p;
    checkpoint_ticks_ = ticks(p.checkpoint_s, dt);
    if (checkpoint_ticks_ < 1) checkpoint_ticks_ = 1;
    clear_ticks_ = ticks(p.clear_s, dt);
    backoff_ticks_ = ticks(p.backoff_s, dt);
    step_out_ = rate(p.fade_out_s, dt);
    step_in_ = rate(p.fade_in_s, dt);
    reset();
    return config_ok();
  }

  void reset() noexcept {
    state_ = State::nominal;
    share_ = Scalar(1);
    since_checkpoint_ = 0;
    clear_left_ = 0;
    alarms_ = 0;
    repeats_ = 0;
    since_resume_ = 0;
    resumed_once_ = false;
  }

  /// One tick with the cascade's alarm (false while disabled).
  SupervisorAction update(bool alarm) noexcept {
    SupervisorAction a;
    if (!params_.enabled) return a;
    if (alarm) {
      if (state_ == State::nominal) {
        a.restore = true;
        ++alarms_;
        const bool soon = resumed_once_ && since_resume_ <= backoff_ticks_;
        repeats_ = soon ? (repeats_ < 5 ? repeats_ + 1 : 5) : 0;
      }
      state_ = State::alarm;
      clear_left_ = clear_ticks_ << repeats_;
    }
    switch (state_) {
      case State::nominal:
        if (since_resume_ <= backoff_ticks_) ++since_resume_;
        if (++since_checkpoint_ >= checkpoint_ticks_) {
          since_checkpoint_ = 0;
          a.checkpoint = true;
        }
        break;
      case State::alarm:
        a.share_changed = fade(-step_out_);
        if (!alarm && clear_left_-- <= 0) state_ = State::recovering;
        break;
      case State::recovering:
        a.share_changed = fade(step_in_);
        if (!(share_ < Scalar(1))) {
          state_ = State::nominal;
          since_checkpoint_ = 0;
          since_resume_ = 0;
          resumed_once_ = true;
          a.resume = true;
        }
        break;
    }
    return a;
  }

  State state() const noexcept { return state_; }
  /// The adaptive share w in [0, 1].
  Scalar share() const noexcept { return share_; }
  /// Alarms raised (entries into State::alarm from nominal) since reset().
  long alarms() const noexcept { return alarms_; }
  const SupervisorParams<Scalar>& params() const noexcept { return params_; }

 private:
  static long ticks(Scalar s, Scalar dt) noexcept {
    return static_cast<long>(std::lround(static_cast<double>(s / dt)));
  }
  // Change of w per tick for a ramp of s seconds (0 s: at once).
  static Scalar rate(Scalar s, Scalar dt) noexcept { return s > Scalar(0) ? dt / s : Scalar(2); }
  bool fade(Scalar d) noexcept {
    const Scalar before = share_;
    Scalar w = share_ + d;
    share_ = w < Scalar(0) ? Scalar(0) : (w > Scalar(1) ? Scalar(1) : w);
    return share_ < before || share_ > before;
  }

  SupervisorParams<Scalar> params_{};
  State state_ = State::nominal;
  Scalar share_ = Scalar(1);
  long checkpoint_ticks_ = 200;
  long since_checkpoint_ = 0;
  long clear_ticks_ = 400;
  long clear_left_ = 0;
  long alarms_ = 0;
  long backoff_ticks_ = 4000;
  long since_resume_ = 0;
  int repeats_ = 0;
  bool resumed_once_ = false;
  Scalar step_out_ = Scalar(0.05);
  Scalar step_in_ = Scalar(0.0025);
};

namespace detail {
// The augmentation declares `static constexpr bool supervisable = true`.
template <class A, class = void>
struct declares_supervisable : std::false_type {};
template <class A>
struct declares_supervisable<A, std::void_t<decltype(A::supervisable)>>
    : std::bool_constant<bool(A::supervisable)> {};
// Its members, found only to check the declaration against them.
template <class A, class = void>
struct has_supervision_members : std::false_type {};
template <class A>
struct has_supervision_members<A, std::void_t<decltype(std::declval<A&>().checkpoint()),
                                              decltype(bool(std::declval<A&>().restore_checkpoint())),
                                              decltype(std::declval<A&>().suspend(true)),
                                              decltype(std::declval<A&>().set_share(
                                                  typename A::scalar_type(1)))>> : std::true_type {};
template <class A, class = void>
struct has_checkpoint : std::false_type {};
template <class A>
struct has_checkpoint<A, std::void_t<decltype(std::declval<A&>().checkpoint())>> : std::true_type {};

/// An augmentation the supervisor acts on: it declares `static constexpr bool supervisable = true`
/// and has checkpoint(), bool restore_checkpoint(), suspend(bool) and set_share(scalar_type)
/// (RcacAugmentation). A declaration without all four members, or a checkpoint() without the
/// declaration, does not compile.
template <class A>
struct can_supervise {
  static_assert(!declares_supervisable<A>::value || has_supervision_members<A>::value,
                "the augmentation declares supervisable = true but lacks one of checkpoint(), "
                "bool restore_checkpoint(), suspend(bool), set_share(scalar_type)");
  static_assert(declares_supervisable<A>::value || !has_checkpoint<A>::value,
                "the augmentation has checkpoint() but does not declare "
                "static constexpr bool supervisable = true");
  static constexpr bool value = declares_supervisable<A>::value;
};
}  // namespace detail

}  // namespace rcac::control
