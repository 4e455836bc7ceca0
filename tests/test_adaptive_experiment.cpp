// The paper's claims as tests on the reference plant (docs/results.md): the adaptive autopilot
// beats detuned fixed gains in J_r; with gyro noise the pitch-rate gains without a deadzone move
// farther than with N1; no run is non-finite and a seed reproduces its summary. Flights use
// examples/quadcopter/experiment.cpp (fly(), run_experiment()), which fly the program's one
// flight runner (flight_impl.hpp).
#include <catch2/catch.hpp>

#include <cmath>

#include "experiment.hpp"

using namespace rcac;
using namespace quadcopter::experiment;

namespace {
/// The adaptive autopilot at gyro noise 0.05 rad/s for 300 s (docs/results.md), without deadzone
/// and with N1 at s = 0.15 rad/s = 3 sigma: the two flights of `seed`.
std::pair<FlightResult, FlightResult> none_and_n1(std::uint64_t seed) {
  FlightSpec s;
  s.adaptive = true;
  s.gyro_noise = 0.05;
  s.duration = 300;
  s.seed = seed;
  FlightResult none = fly(s, nullptr);
  s.deadzone.kind = DeadzoneKind::hard;
  s.deadzone.hard.s = 0.15f;
  FlightResult n1 = fly(s, nullptr);
  REQUIRE(none.finite);
  REQUIRE(n1.finite);
  return {none, n1};
}
}  // namespace

TEST_CASE("experiment: with detuned fixed gains the adaptive autopilot tracks better",
          "[experiment]") {
  // alpha = 0.5, the Hilbert mission (~86 s) + 5 s of hover, default gyro noise.
  FlightSpec s;
  s.alpha = 0.5;
  s.seed = 2;
  const FlightResult fixed = fly(s, nullptr);
  s.adaptive = true;
  const FlightResult adaptive = fly(s, nullptr);
  REQUIRE(fixed.finite);
  REQUIRE(adaptive.finite);
  INFO("J_r fixed " << fixed.J_r << " m, adaptive " << adaptive.J_r << " m");
  // docs/results.md: 0.238 vs 0.089 m at this noise (0.124 vs 0.046 at 0.05 rad/s): the adaptive
  // G_r/G_v restore most of the halved gains. 0.6 leaves room for seeds and rounding.
  CHECK(adaptive.J_r < 0.6 * fixed.J_r);
  // The detuned fixed-gain autopilot itself is worse than the nominal one (the test is not empty).
  FlightSpec nominal;
  CHECK(fly(nominal, nullptr).J_r < fixed.J_r);
}

TEST_CASE("experiment: with gyro noise the pitch-rate gains drift less with N1", "[experiment]") {
  // The reference experiment's conditions (docs/results.md): gyro noise 0.05 rad/s, 300 s (the
  // mission, then ~210 s of hover), N1 with s = 0.15 rad/s = 3 sigma. In the second half of the
  // flight (hover) theta_pitch keeps growing without a deadzone; on the default loop (PX4 v1.15
  // at 800 Hz, x500-gz) over seeds 1-4 the growth was 0.083-0.098 without and 0.026-0.029 with N1
  // (ratio 3.0-3.6; on the paper-era loop 0.0222 and 0.0084, ratio 2.5-2.8). A factor 2 is the
  // margin; both must grow for the comparison to mean anything.
  const auto [none, n1] = none_and_n1(5);  // 5: not one of the seeds the numbers above came from
  INFO("growth none " << none.pitch_gain_growth << ", N1 " << n1.pitch_gain_growth);
  CHECK(none.pitch_gain_growth > 0.01);
  CHECK(none.pitch_gain_growth > 2.0 * n1.pitch_gain_growth);
  CHECK(none.pitch_gain_drift >= n1.pitch_gain_drift);
}

TEST_CASE("experiment: every run is finite and a seed reproduces the summary", "[experiment]") {
  ExperimentOptions o;
  o.alphas = {0.5};
  o.seeds = {1};
  o.duration = 25;
  o.gyro_noise = 0.05;
  o.deadzone.dz.hard.s = 0.15f;
  std::string err;
  const auto a = run_experiment(o, &err);
  REQUIRE(err.empty());
  REQUIRE(a.size() == std::size_t(kNumConfigs));
  for (const auto& r : a) {
    INFO(kConfigurations[r.config].name);
    CHECK(r.result.finite);
    CHECK(std::isfinite(r.result.J_r));
    CHECK(std::isfinite(r.result.J_omega));
    CHECK(std::isfinite(r.result.hf_moment_ratio));
    CHECK(r.result.hf_moment_ratio >= 0.0);
    CHECK(r.result.hf_moment_ratio <= 1.0);
    CHECK(std::isfinite(r.result.pitch_gain_drift));
    CHECK(std::isfinite(r.result.oscillation.peak_to_floor));
  }
  const auto b = run_experiment(o, &err);
  CHECK(summary_json(a, o) == summary_json(b, o));
  o.threads = 1;  // the thread schedule does not matter either
  CHECK(summary_json(run_experiment(o, &err), o) == summary_json(a, o));
}

TEST_CASE("experiment: the HF ratio of a known signal", "[experiment]") {
  // 1 Hz and 50 Hz sines of equal amplitude at 400 Hz: half the energy above 10 Hz.
  std::vector<double> x(4096);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double t = double(i) / 400.0;
    x[i] = std::sin(2 * M_PI * 1.5625 * t) + std::sin(2 * M_PI * 50.0 * t);
  }
  CHECK(hf_ratio(x, 400.0, 10.0) == Approx(0.5).margin(1e-6));
  CHECK(hf_ratio(x, 400.0, 100.0) == Approx(0.0).margin(1e-9));
}

TEST_CASE("experiment: --seeds takes lists and ranges and rejects the rest", "[experiment]") {
  std::vector<std::uint64_t> seeds{99};
  std::string why;
  REQUIRE(parse_seeds("1,2,3", seeds, why));
  CHECK(seeds == std::vector<std::uint64_t>{1, 2, 3});
  REQUIRE(parse_seeds("4-9", seeds, why));
  CHECK(seeds == std::vector<std::uint64_t>{4, 5, 6, 7, 8, 9});
  REQUIRE(parse_seeds("7,1-3", seeds, why));
  CHECK(seeds == std::vector<std::uint64_t>{7, 1, 2, 3});
  REQUIRE(parse_seeds("12", seeds, why));
  CHECK(seeds == std::vector<std::uint64_t>{12});
  for (const char* bad : {"", "0", "-1", "1,,2", "1,", "a", "3-1", "1-", "-", "1-2-3", "2,1-3", "1.5",
                          "1-99999", "12345678901"}) {
    INFO("'" << bad << "'");
    seeds = {99};
    CHECK_FALSE(parse_seeds(bad, seeds, why));
    CHECK_FALSE(why.empty());
    CHECK(seeds == std::vector<std::uint64_t>{99});  // unchanged
  }
}

TEST_CASE("experiment: each drift-protection configuration flies its protection on G_omega",
          "[experiment]") {
  // 120 s, gyro noise 0.05: without a deadzone theta_pitch reaches ~0.21 (seeds 1, 2). The
  // protections at the experiment's values pull it in (sigma ~0.13, e-mod ~0.11, covariance bound
  // ~0.12 on seeds 1, 2); a box of 0.1 holds it at 0.1.
  ExperimentOptions o;
  o.duration = 120;
  o.gyro_noise = 0.05;
  o.protection.box = 0.1;
  const auto flight = [&](int config) {
    std::string err;
    const FlightResult r = fly(spec_for(config, 1.0, 7, o), nullptr, &err);
    REQUIRE(err.empty());
    REQUIRE(r.finite);
    return r;
  };
  const FlightResult none = flight(1);
  INFO("no protection: drift " << none.pitch_gain_drift);
  REQUIRE(none.pitch_gain_drift > 0.15);
  for (int c : {5, 6, 8}) {
    const FlightResult p = flight(c);
    INFO(kConfigurations[c].name << ": drift " << p.pitch_gain_drift);
    CHECK(p.pitch_gain_drift < 0.8 * none.pitch_gain_drift);
    CHECK(p.J_r < 1.1 * none.J_r);  // the tracking is kept
  }
  const FlightResult box = flight(7);
  CHECK(box.pitch_gain_drift <= 0.1 + 1e-6);
  CHECK(box.pitch_gain_drift > 0.099);  // it reaches the bound: the box acts
}

TEST_CASE("experiment: the signal path reaches the flight, 0 everywhere is the ideal loop",
          "[experiment]") {
  FlightSpec s;
  s.adaptive = true;
  s.duration = 20;
  s.gyro_noise = 0.05;
  CHECK(s.signal.gyro_cutoff_hz > 0);  // PX4's path by default (40 Hz, 800 Hz)
  CHECK(s.signal.latency == 2);
  std::string err;
  const FlightResult path = fly(s, nullptr, &err);
  REQUIRE(err.empty());
  s.signal.gyro_cutoff_hz = 0;
  s.signal.latency = 0;
  const FlightResult ideal = fly(s, nullptr, &err);
  REQUIRE(err.empty());
  REQUIRE(path.finite);
  REQUIRE(ideal.finite);
  // The filter removes gyro noise from the moment; the same seed flies differently.
  CHECK_FALSE(path.J_omega == Approx(ideal.J_omega).epsilon(1e-6));
  CHECK(path.hf_moment_ratio < ideal.hf_moment_ratio);
  s.signal.latency = 17;
  CHECK_FALSE(fly(s, nullptr, &err).finite);
  CHECK(err.find("command_latency") != std::string::npos);
}

TEST_CASE("experiment: on the default signal path the no-deadzone adaptive autopilot oscillates and N1 "
          "does not", "[experiment]") {
  // The paper's central claim at the conditions of docs/results.md (gyro noise 0.05 rad/s, alpha 1,
  // 300 s, N1 s = 0.15 rad/s = 3 sigma, the default gyro low-pass and command latency), on seeds
  // that docs/results.md does not use. The oscillation is the measure of oscillation.hpp; N1 must
  // also keep the tracking (J_r within 5 % of the run without deadzone).
  FlightSpec s;
  if (!(s.signal.gyro_cutoff_hz > 0) && s.signal.latency == 0) {
    WARN("the default signal path is off in this build: the claim is not testable here");
    return;
  }
  for (const std::uint64_t seed : {21u, 22u}) {
    const auto [none, n1] = none_and_n1(seed);
    INFO("seed " << seed << ": none " << none.oscillation.detected << " at " << none.oscillation.frequency_hz
                 << " Hz from " << none.oscillation.onset_s << " s, J_r " << none.J_r << "; N1 "
                 << n1.oscillation.detected << " (peak/floor " << n1.oscillation.peak_to_floor << "), J_r "
                 << n1.J_r);
    CHECK(none.oscillation.detected);
    CHECK_FALSE(n1.oscillation.detected);
    CHECK(std::abs(n1.J_r - none.J_r) <= 0.05 * none.J_r);
  }
}
