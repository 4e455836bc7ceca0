// The SISO example's claims: RCAC improves a detuned PI loop, and only with the right sign of N.
#include <catch2/catch.hpp>

#include "../examples/siso/siso.hpp"

TEST_CASE("RCAC augmentation beats the detuned fixed-gain PI on the SISO plant", "[example][siso]") {
  for (double alpha : {0.1, 0.25, 0.5}) {
    rcac_example::SisoOptions o;
    o.alpha = alpha;
    rcac_example::SisoOptions fixed = o;
    fixed.adaptive = false;
    const auto ra = rcac_example::fly_siso(o);
    const auto rf = rcac_example::fly_siso(fixed);
    INFO("alpha " << alpha << ": fixed " << rf.rms_error << ", adaptive " << ra.rms_error);
    REQUIRE(ra.ok);
    REQUIRE(rf.ok);
    // A clear margin, not a rounding difference: at least 20 % lower RMS error.
    CHECK(ra.rms_error < 0.8 * rf.rms_error);
    // The adapted proportional gain adds to the detuned one (the loop needed more gain).
    CHECK(ra.theta_p > 0.0);
  }
}

TEST_CASE("the wrong sign of N does not improve the SISO loop", "[example][siso]") {
  rcac_example::SisoOptions o;
  o.n = +1.0;
  rcac_example::SisoOptions fixed = o;
  fixed.adaptive = false;
  const auto rw = rcac_example::fly_siso(o);
  const auto rf = rcac_example::fly_siso(fixed);
  INFO("fixed " << rf.rms_error << ", adaptive with N > 0 " << rw.rms_error);
  // Either the run blows up (non-finite) or it is no better than the detuned fixed loop.
  CHECK((!rw.ok || rw.rms_error >= rf.rms_error));
}
