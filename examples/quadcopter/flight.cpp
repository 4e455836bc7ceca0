// quadcopter program: the flight's instantiations (the only translation unit with the autopilot
// templates), the controller dispatch and the CSV writer.
#include "flight.hpp"

#include <charconv>
#include <iterator>
#include <system_error>
#include <type_traits>

#include "../common/output_file.hpp"
#include "flight_impl.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac_config_impl.hpp"

namespace quadcopter {

static_assert(kMaxLatency == rcac::vehicle::kMaxCommandLatency, "flight.hpp: kMaxLatency");
static_assert(!(kDeadzoneWidth < rcac::vehicle::kRateDeadzoneWidth) &&
                  !(kDeadzoneWidth > rcac::vehicle::kRateDeadzoneWidth),
              "flight.hpp: kDeadzoneWidth");

using FixedDouble = rcac::vehicle::Autopilot<double>;
using FixedFloat = rcac::vehicle::Autopilot<float>;

template FlightSummary fly<FixedDouble>(const FlightOptions&, RowSink*,
                                        void (*)(FixedDouble&, const FlightOptions&));
template FlightSummary fly<FixedFloat>(const FlightOptions&, RowSink*,
                                       void (*)(FixedFloat&, const FlightOptions&));

using AdaptiveDouble = rcac::vehicle::AdaptiveAutopilot<double>;
using AdaptiveFloat = rcac::vehicle::AdaptiveAutopilot<float>;

namespace {

template <class S>
typename rcac::Deadzone<S>::Params pitch_deadzone(const FlightOptions& o,
                                                  typename rcac::Deadzone<S>::Params dz) {
  // The program's spellings are the library's aliases (n1, n2, n3; --deadzone lists them).
  rcac::DeadzoneKind kind{};
  if (!rcac::from_string(o.deadzone.c_str(), kind) || o.deadzone != rcac::to_alias(kind))
    throw FlightError("deadzone", "unknown deadzone '" + o.deadzone + "' (none, n1, n2, n3)");
  dz.kind = kind;
  return dz;
}

/// Switches on one more drift protection of a G_omega axis (FlightOptions::rate_protection).
template <class A>
void rate_protection(A& a, const FlightOptions& o) {
  using S = std::decay_t<decltype(a.updater.p0(0, 0))>;
  auto& p = a.protection;
  if (o.rate_protection == "none") return;
  if (o.rate_protection == "sigma") {
    p.sigma_mod = true;
    p.leakage.sigma = S(o.sigma_mod);
  } else if (o.rate_protection == "emod") {
    p.e_mod = true;
    p.e_modification.sigma = S(o.e_mod);
  } else if (o.rate_protection == "projection") {
    p.projection = true;
    p.box.lower.setConstant(S(-o.box));
    p.box.upper.setConstant(S(o.box));
  } else if (o.rate_protection == "covbound") {
    p.covariance_bound = true;
    p.covariance.max = S(o.cov_max) * a.updater.p0.trace();
    p.covariance.measure = rcac::CovarianceMeasure::trace;
    p.covariance.action = rcac::CovarianceAction::rescale;
  } else {
    throw FlightError("rate_protection", "unknown protection '" + o.rate_protection +
                                             "' (none, sigma, emod, projection, covbound)");
  }
}

// The adaptive autopilot's augmentations: the hyperparameter file if given (with the pitch-rate
// deadzone kind of --deadzone when deadzone_over_file), else docs/algorithm.md §9 defaults (with
// the rate loop's plausibility gate unless --gate off) with the pitch deadzone as asked, the
// attitude deadzone (--dz-att, default kAttitudeDeadzone), the box projections on G_q and
// G_omega (--att-box, --rate-box; kAttitudeBox, kRateBox) and the leakage on G_v (--vel-leak;
// kVelocityLeakage), 0 leaving the defaults' none; then G_omega's P0 (--rate-p0) and one more
// drift protection (--rate-protection).
template <class AP>
void setup_adaptive(AP& ap, const FlightOptions& o) {
  using S = typename AP::scalar_type;
  rcac::vehicle::AdaptiveParams<S> p;
  if (o.rcac) {
    p = resolve(*o.rcac, ap.params());
    if (o.rate_p0 > 0.0)
      for (auto& a : p.rate) a.updater.set_p0(S(o.rate_p0));
    if (o.deadzone_over_file) rcac::vehicle::deadzone_on_pitch(p, pitch_deadzone<S>(o, p.rate[1].deadzone));
  } else {
    p = rcac::vehicle::default_adaptive_params(ap.params());
    if (o.rate_p0 > 0.0)
      for (auto& a : p.rate) a.updater.set_p0(S(o.rate_p0));
    typename rcac::Deadzone<S>::Params dz;
    dz.hard.s = S(o.dz_s);
    dz.cubic.s1 = S(o.dz_s1);
    dz.cubic.a = S(o.dz_a);
    dz.smooth.s1 = S(o.dz_s1);
    dz.smooth.s2 = S(o.dz_s2);
    rcac::vehicle::deadzone_on_pitch(p, pitch_deadzone<S>(o, dz));
    if (!o.gate)
      for (auto& a : p.rate) a.gate.enabled = false;
    const double dz_att = o.dz_att >= 0.0 ? o.dz_att : rcac::vehicle::kAttitudeDeadzone;
    const double att_box = o.att_box >= 0.0 ? o.att_box : rcac::vehicle::kAttitudeBox;
    const double rate_box = o.rate_box >= 0.0 ? o.rate_box : rcac::vehicle::kRateBox;
    const double vel_leak = o.vel_leak >= 0.0 ? o.vel_leak : rcac::vehicle::kVelocityLeakage;
    if (dz_att > 0.0) rcac::vehicle::attitude_deadzone(p, S(dz_att));
    if (att_box > 0.0) rcac::vehicle::attitude_projection(p, S(att_box));
    if (rate_box > 0.0) rcac::vehicle::rate_projection(p, S(rate_box));
    if (vel_leak > 0.0) rcac::vehicle::velocity_leakage(p, S(vel_leak));
  }
  for (auto& a : p.rate) rate_protection(a, o);
  detail::check(rcac::vehicle::configure_adaptive(ap, p));
  if (o.dz_width_auto) {
    // The pitch-rate deadzone's width from the noise floor of its error (NoiseFloor, the
    // library's defaults: 3 sigma-hat within [0.005, 0.5] rad/s, quiet while |rate set-point| <=
    // 0.3 rad/s), starting from the configured width.
    const auto& dz = p.rate[1].deadzone;
    if (dz.kind == rcac::DeadzoneKind::none)
      throw FlightError("dz_width", "auto needs a pitch-rate deadzone (--deadzone n1, n2 or n3)");
    rcac::NoiseFloorParams<S> nf;
    nf.initial_width = dz.kind == rcac::DeadzoneKind::hard    ? dz.hard.s
                       : dz.kind == rcac::DeadzoneKind::cubic ? dz.cubic.s1
                                                              : dz.smooth.s1;
    nf.width_min = std::min(nf.width_min, nf.initial_width);
    nf.width_max = std::max(nf.width_max, nf.initial_width);
    detail::check(ap.rate_loop().axis(1).augmentation().configure_auto_width(true, nf));
  }
}
}  // namespace

template FlightSummary fly<AdaptiveDouble>(const FlightOptions&, RowSink*,
                                           void (*)(AdaptiveDouble&, const FlightOptions&));
template FlightSummary fly<AdaptiveFloat>(const FlightOptions&, RowSink*,
                                          void (*)(AdaptiveFloat&, const FlightOptions&));

FlightSummary fly(const FlightOptions& options, RowSink* sink) {
  if (options.controller == "fixed") {
    if (options.deadzone != "none")
      throw FlightError("deadzone", "a deadzone needs --controller adaptive");
    if (options.rate_protection != "none")
      throw FlightError("rate_protection", "a drift protection needs --controller adaptive");
    if (options.dz_width_auto) throw FlightError("dz_width", "auto needs --controller adaptive");
    return options.single_precision ? fly<FixedFloat>(options, sink)
                                    : fly<FixedDouble>(options, sink);
  }
  if (options.controller == "adaptive") {
    return options.single_precision
               ? fly<AdaptiveFloat>(options, sink, &setup_adaptive<AdaptiveFloat>)
               : fly<AdaptiveDouble>(options, sink, &setup_adaptive<AdaptiveDouble>);
  }
  throw FlightError("controller",
                    "unknown controller '" + options.controller + "' (fixed, adaptive)");
}

const std::vector<std::string>& sensor_channel_names() {
  static const std::vector<std::string> names(std::begin(rcac::vehicle::kSensorChannelNames),
                                              std::end(rcac::vehicle::kSensorChannelNames));
  return names;
}

std::vector<std::string> log_columns() {
  std::vector<std::string> names;
  detail::visit_row(rcac::vehicle::SimulationRecord<double>{}, detail::Theta{}, detail::Health{}, 1.0,
                    [&](const char* name, double) { names.emplace_back(name); });
  return names;
}

CsvWriter::CsvWriter(const std::string& path)
    : file_(std::make_unique<rcac_examples::OutputFile>(path)), f_(file_->get()) {
  buffer_.reserve(1 << 16);
}

CsvWriter::~CsvWriter() = default;  // not closed: the temporary file is removed

void CsvWriter::begin(const std::vector<std::string>& columns) {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) buffer_ += ',';
    buffer_ += columns[i];
  }
  buffer_ += '\n';
}

void CsvWriter::row(const std::vector<double>& values) {
  char tmp[32];
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) buffer_ += ',';
    // Shortest representation that reads back to the same double ("nan", "inf" as such).
    const std::to_chars_result r = std::to_chars(tmp, tmp + sizeof tmp, values[i]);
    buffer_.append(tmp, r.ptr);
  }
  buffer_ += '\n';
  if (buffer_.size() > (1u << 16) - 4096) {
    if (std::fwrite(buffer_.data(), 1, buffer_.size(), f_) != buffer_.size())
      throw std::runtime_error("write error");
    buffer_.clear();
  }
}

void CsvWriter::close() {
  if (f_ == nullptr) return;
  const bool ok = std::fwrite(buffer_.data(), 1, buffer_.size(), f_) == buffer_.size();
  buffer_.clear();
  f_ = nullptr;
  if (!ok) {
    file_.reset();
    throw std::runtime_error("write error");
  }
  file_->commit();
  file_.reset();
}

}  // namespace quadcopter
