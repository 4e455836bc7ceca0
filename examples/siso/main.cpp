// SISO example: a detuned PI loop on a lagged, delayed plant, with and without RCAC augmentation.
//
//   siso [alpha]
//
// Prints the RMS tracking error of the detuned fixed-gain PI, of the same PI augmented by RCAC,
// and of the well-tuned PI for reference.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "siso.hpp"

int main(int argc, char** argv) {
  rcac_example::SisoOptions o;
  if (argc == 2 && (std::strcmp(argv[1], "-h") == 0 || std::strcmp(argv[1], "--help") == 0)) {
    std::printf(
        "usage: siso [ALPHA]\n"
        "Runs a PI loop detuned by ALPHA (a finite number >= 0, default %g) on a lagged, delayed\n"
        "first-order plant, with and without RCAC augmentation, and prints the RMS tracking\n"
        "error of each and of the tuned PI (alpha = 1) for reference.\n",
        o.alpha);
    return 0;
  }
  if (argc > 2) {
    std::fprintf(stderr, "siso: expected at most one argument, alpha (siso --help)\n");
    return 2;
  }
  if (argc == 2) {
    char* end = nullptr;
    o.alpha = std::strtod(argv[1], &end);
    if (end == argv[1] || *end != '\0' || !std::isfinite(o.alpha) || !(o.alpha >= 0.0)) {
      std::fprintf(stderr, "siso: alpha must be a finite number >= 0, got '%s' (siso --help)\n",
                   argv[1]);
      return 2;
    }
  }
  rcac_example::SisoOptions fixed = o;
  fixed.adaptive = false;
  rcac_example::SisoOptions tuned = fixed;
  tuned.alpha = 1.0;
  const auto rf = rcac_example::fly_siso(fixed);
  const auto ra = rcac_example::fly_siso(o);
  const auto rt = rcac_example::fly_siso(tuned);
  if (!rf.ok || !ra.ok || !rt.ok) {
    std::fprintf(stderr, "siso: a run failed (invalid configuration or non-finite values)\n");
    return 1;
  }
  std::printf("plant y(k+1) = %.3g y(k) + %.3g u(k-1); PI Kp = %.3g, Ki = %.3g, detuned by alpha = %.3g\n", o.a,
              o.b, o.kp, o.ki, o.alpha);
  std::printf("RMS tracking error (second half of %d steps):\n", o.steps);
  std::printf("  fixed-gain PI, alpha = %-5.3g  %.4f\n", o.alpha, rf.rms_error);
  std::printf("  + RCAC augmentation          %.4f   (adapted gains Kp %+.4f, Ki %+.4f)\n", ra.rms_error, ra.theta_p,
              ra.theta_i);
  std::printf("  fixed-gain PI, alpha = 1      %.4f   (for reference)\n", rt.rms_error);
  return 0;
}
