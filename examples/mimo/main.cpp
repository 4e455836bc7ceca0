// MIMO example: Johansson's quadruple tank (mimo.hpp) under two detuned decentralised PI loops,
// augmented by two SISO RCAC updaters or by one MIMO RCAC updater.
//
//   mimo [alpha]
//
// Prints the RMS tracking error of each controller and the interaction error (a loop's error just
// after only the other loop's reference stepped).
#include <cstdio>
#include <cstdlib>

#include "mimo.hpp"

int main(int argc, char** argv) {
  rcac_example::MimoOptions o;
  if (argc > 2) {
    std::fprintf(stderr, "mimo: expected at most one argument, alpha\n");
    return 2;
  }
  if (argc == 2) {
    char* end = nullptr;
    o.alpha = std::strtod(argv[1], &end);
    if (end == argv[1] || *end != '\0' || !(o.alpha >= 0.0)) {
      std::fprintf(stderr, "mimo: alpha must be a number >= 0, got '%s'\n", argv[1]);
      return 2;
    }
  }
  std::printf("quadruple tank (Johansson 2000, P-), Ts = %.3g s; PI Kp = %.3g, Ki = %.3g per loop, detuned by alpha = %.3g\n",
              o.ts, o.kp, o.ki, o.alpha);
  std::printf("RMS over the second half of %d steps:      tracking  interaction\n", o.steps);
  using rcac_example::Adaptive;
  for (const Adaptive a : {Adaptive::none, Adaptive::siso, Adaptive::mimo_block, Adaptive::mimo_shared}) {
    rcac_example::MimoOptions run = o;
    run.adaptive = a;
    const auto r = rcac_example::fly_mimo(run);
    if (!r.ok) {
      std::fprintf(stderr, "mimo: the run '%s' failed (invalid configuration or non-finite values)\n",
                   rcac_example::to_string(a));
      return 1;
    }
    std::printf("  %-38s %8.4f  %8.4f\n", rcac_example::to_string(a), r.rms_error, r.rms_cross);
  }
  rcac_example::MimoOptions tuned = o;
  tuned.alpha = 1.0;
  tuned.adaptive = Adaptive::none;
  const auto rt = rcac_example::fly_mimo(tuned);
  std::printf("  %-38s %8.4f  %8.4f\n", "fixed PI, alpha = 1 (for reference)", rt.rms_error, rt.rms_cross);
  return 0;
}
