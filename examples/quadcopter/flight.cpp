// quadcopter program: the flight's instantiations (the only translation unit with the autopilot
// templates), the controller dispatch and the CSV writer.
#include "flight.hpp"

#include <charconv>
#include <iterator>
#include <system_error>

#include "../common/output_file.hpp"
#include "flight_impl.hpp"
#include "rcac_config_impl.hpp"
#include "rcac/vehicle/adaptive_autopilot.hpp"

namespace quadcopter {

using FixedDouble = rcac::vehicle::Autopilot<double>;
using FixedFloat = rcac::vehicle::Autopilot<float>;

template FlightSummary fly<FixedDouble>(const FlightOptions&, RowSink*,
                                        void (*)(FixedDouble&, const FlightOptions&));
template FlightSummary fly<FixedFloat>(const FlightOptions&, RowSink*,
                                       void (*)(FixedFloat&, const FlightOptions&));

using AdaptiveDouble = rcac::vehicle::AdaptiveAutopilot<double>;
using AdaptiveFloat = rcac::vehicle::AdaptiveAutopilot<float>;

namespace {
// The adaptive autopilot's augmentations: the hyperparameter file if given, else docs/algorithm.md
// §9 defaults (with the rate loop's plausibility gate unless --gate off) with the pitch
// deadzone as asked, the attitude deadzone (--dz-att, default kAttitudeDeadzone) and the box
// projections on G_q and G_omega (--att-box, --rate-box; kAttitudeBox, kRateBox) and the leakage on
// G_v (--vel-leak; kVelocityLeakage).
template <class AP>
void setup_adaptive(AP& ap, const FlightOptions& o) {
  using S = typename AP::scalar_type;
  if (o.rcac) {
    detail::check(rcac::vehicle::configure_adaptive(ap, resolve(*o.rcac, ap.params())));
    return;
  }
  auto p = rcac::vehicle::default_adaptive_params(ap.params());
  typename rcac::Deadzone<S>::Params dz;
  if (o.deadzone == "none") dz.kind = rcac::DeadzoneKind::none;
  else if (o.deadzone == "n1") dz.kind = rcac::DeadzoneKind::hard;
  else if (o.deadzone == "n2") dz.kind = rcac::DeadzoneKind::cubic;
  else if (o.deadzone == "n3") dz.kind = rcac::DeadzoneKind::smooth;
  else throw FlightError("deadzone", "unknown deadzone '" + o.deadzone + "' (none, n1, n2, n3)");
  dz.hard.s = S(o.dz_s);
  dz.cubic.s1 = S(o.dz_s1);
  dz.cubic.a = S(o.dz_a);
  dz.smooth.s1 = S(o.dz_s1);
  dz.smooth.s2 = S(o.dz_s2);
  rcac::vehicle::deadzone_on_pitch(p, dz);
  if (!o.gate)
    for (auto& a : p.rate) a.gate.enabled = false;
  rcac::vehicle::attitude_deadzone(
      p, S(o.dz_att >= 0.0 ? o.dz_att : rcac::vehicle::kAttitudeDeadzone));
  rcac::vehicle::attitude_projection(
      p, S(o.att_box >= 0.0 ? o.att_box : rcac::vehicle::kAttitudeBox));
  rcac::vehicle::rate_projection(p, S(o.rate_box >= 0.0 ? o.rate_box : rcac::vehicle::kRateBox));
  rcac::vehicle::velocity_leakage(
      p, S(o.vel_leak >= 0.0 ? o.vel_leak : rcac::vehicle::kVelocityLeakage));
  detail::check(rcac::vehicle::configure_adaptive(ap, p));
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
