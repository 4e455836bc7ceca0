// The MIMO example's claims (examples/mimo/README.md): on the quadruple tank every RCAC variant
// improves the detuned decentralised PI; one MIMO updater with the shared regressor beats two SISO
// updaters, clearly in the interaction error and slightly in tracking; with the block regressor it
// does as well as the two SISO updaters (H_1 is nearly diagonal).
#include <catch2/catch.hpp>

#include "../examples/mimo/mimo.hpp"

TEST_CASE("MIMO RCAC on the quadruple tank", "[example][mimo]") {
  using rcac_example::Adaptive;
  for (const double alpha : {0.1, 0.2, 0.5}) {
    const auto fly = [&](Adaptive a) {
      rcac_example::MimoOptions o;
      o.alpha = alpha;
      o.adaptive = a;
      const auto r = rcac_example::fly_mimo(o);
      REQUIRE(r.ok);
      return r;
    };
    const auto fixed = fly(Adaptive::none);
    const auto siso = fly(Adaptive::siso);
    const auto block = fly(Adaptive::mimo_block);
    const auto shared = fly(Adaptive::mimo_shared);
    INFO("alpha " << alpha << ": fixed " << fixed.rms_error << "/" << fixed.rms_cross << ", SISO " << siso.rms_error
                  << "/" << siso.rms_cross << ", MIMO block " << block.rms_error << "/" << block.rms_cross
                  << ", MIMO shared " << shared.rms_error << "/" << shared.rms_cross);
    CHECK(siso.rms_error < 0.9 * fixed.rms_error);
    CHECK(shared.rms_error < siso.rms_error);
    CHECK(shared.rms_cross < 0.9 * siso.rms_cross);
    CHECK(std::fabs(block.rms_error - siso.rms_error) < 0.02 * siso.rms_error);
  }
}
