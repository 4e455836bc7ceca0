// Closed-loop real-time factor: the simulation (plant + sensors + wind + faults + autopilot,
// include/rcac/sim/simulation.hpp, default SimulationParams: sensor noise, default wind) flying the
// order-2 Hilbert mission (4 x 4 grid, 5 m, 10 m up) from the ground for 60 s of simulated time
// (24,000 autopilot ticks at 400 Hz, 3 plant RK4 steps each), on one thread. Fixed: Autopilot<float>;
// adaptive: AdaptiveAutopilot<float> with default_adaptive_params (RCAC on all 12 axes).
// Wall time by std::chrono::steady_clock, REPS runs (argv[1], default 5) after one untimed run; prints
//   RTF <variant> <median ns per mission> <ticks> <min ns> <max ns> <final |r - r_sp| m>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "rcac/autopilot/adaptive_autopilot.hpp"
#include "rcac/sim/mission.hpp"
#include "rcac/sim/simulation.hpp"

namespace {

using namespace rcac::vehicle;

constexpr double kMission = 60.0;  // s of simulated flight

template <class AP, class Setup>
void measure(const char* name, int reps, Setup setup) {
  HilbertParams<double> hp;
  std::array<Vec3<double>, 16> wp{};
  int n = 0;
  if (!hilbert_waypoints(hp, wp.data(), 16, n).ok()) std::abort();
  Mission<double, 16> mission;
  if (!mission.configure(MissionParams<double>{}, Vec3<double>::Zero(), wp.data(), n).ok()) std::abort();
  std::vector<double> ns;
  long ticks = 0;
  double err = 0;
  for (int rep = -1; rep < reps; ++rep) {  // rep −1: untimed warm-up
    Simulation<AP> sim;
    if (!sim.configure(SimulationParams{}, AutopilotParams<float>{}).ok()) std::abort();
    setup(sim);
    sim.reset();
    const auto t0 = std::chrono::steady_clock::now();
    long k = 0;
    double checksum = 0;
    for (; double(k) * sim.period() < kMission; ++k) {
      const auto sp = mission.setpoint(double(k) * sim.period());
      const auto r = sim.step(sp);
      checksum += r.command.sum();
    }
    const auto t1 = std::chrono::steady_clock::now();
    if (!std::isfinite(checksum)) std::abort();  // non-finite command: the run would not mean anything
    ticks = k;
    err = (sim.plant().state().position - mission.setpoint(double(k) * sim.period()).position).norm();
    if (rep >= 0) ns.push_back(double(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
  }
  std::sort(ns.begin(), ns.end());
  std::printf("RTF %s %.0f %ld %.0f %.0f %.4f\n", name, ns[ns.size() / 2], ticks, ns.front(), ns.back(), err);
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 5;
  measure<Autopilot<float>>("fixed", reps, [](Simulation<Autopilot<float>>&) {});
  measure<AdaptiveAutopilot<float>>("adaptive", reps, [](Simulation<AdaptiveAutopilot<float>>& sim) {
    auto& ap = sim.autopilot();
    if (!configure_adaptive(ap, default_adaptive_params(ap.params())).ok()) std::abort();
  });
  return 0;
}
