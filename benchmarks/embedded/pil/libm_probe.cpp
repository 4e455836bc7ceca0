// Newlib's float libm on the Cortex-M against the host's (docs/benchmarks.md "Processor in the
// loop"): the functions the autopilot calls every tick (atan2f, sinf, cosf in the attitude
// error's yaw part; erff, expf, tanhf, atanf in the adaptive loops' normalisations) on the same
// pseudo-random inputs as libm_probe.py, whose results it writes as raw bits to "probe.out"
// (semihosting, QEMU's working directory); libm_probe.py compares them with the host's libm.
#include <cmath>
#include <cstdint>

extern "C" int semihost_call(int op, const void* arg);  // startup.S

namespace {
constexpr std::uint32_t kInputs = 20000;
constexpr int kBlock = 1024;
std::uint32_t g_block[kBlock];

/// The inputs: x_k = (k-th 24-bit value of the LCG) / 2^24 scaled to [lo, hi).
struct Lcg {
  std::uint32_t s = 12345u;
  float next(float lo, float hi) {
    s = s * 1664525u + 1013904223u;
    return lo + (hi - lo) * static_cast<float>(s >> 8) * (1.0f / 16777216.0f);
  }
};

std::uint32_t bits(float x) {
  std::uint32_t w;
  __builtin_memcpy(&w, &x, 4);
  return w;
}
}  // namespace

int main() {
  static const char name[] = "probe.out";
  const std::uint32_t open_args[3] = {static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(name)), 5u,
                                      sizeof name - 1};
  const int fd = semihost_call(0x01, open_args);
  if (fd < 0) return 1;
  Lcg g;
  int n = 0;
  const auto put = [&](float v) {
    g_block[n++] = bits(v);
    if (n == kBlock) {
      const std::uint32_t args[3] = {static_cast<std::uint32_t>(fd),
                                     static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(g_block)),
                                     4u * kBlock};
      (void)semihost_call(0x05, args);
      n = 0;
    }
  };
  // Per input, in this order: atan2f(y, x), sinf(a), cosf(a), erff(e), expf(-e*e), tanhf(e), atanf(e).
  for (std::uint32_t k = 0; k < kInputs; ++k) {
    const float y = g.next(-1.0f, 1.0f), x = g.next(-1.0f, 1.0f), a = g.next(-3.2f, 3.2f), e = g.next(-3.0f, 3.0f);
    put(std::atan2(y, x));
    put(std::sin(a));
    put(std::cos(a));
    put(std::erf(e));
    put(std::exp(-e * e));
    put(std::tanh(e));
    put(std::atan(e));
  }
  while (n != 0) put(0.0f);  // pad the last block
  return 0;
}
