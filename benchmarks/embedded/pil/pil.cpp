// The processor-in-the-loop image (docs/benchmarks.md "Processor in the loop"): the float
// autopilot, fixed-gain or adaptive, on the bare Cortex-M under QEMU, driven tick by tick by the
// host's flight runner (quadcopter fly --pil) through semihosting. The host's plant, sensors and
// mission stay on the host; this image only configures the autopilot from the host's parameters
// (pil_protocol.hpp) and steps it.
//
// Transport: semihosting SYS_OPEN/SYS_READ/SYS_WRITE on two named pipes, "pil.in" (host -> image)
// and "pil.out" (image -> host), in QEMU's working directory (-semihosting-config target=native
// makes QEMU open them on the host). Every tick is measured as harness.cpp measures a kernel
// call: SysTick read, the step through a function pointer, SysTick read, in the same non-inlined
// timed_call(); the semihosting calls lie outside that window, so under -icount (a fixed number of
// virtual nanoseconds per instruction) a blocking read costs the measured tick nothing.
#include <cstdint>

#include "../systick.hpp"
#include "pil_protocol.hpp"
#include "rcac/autopilot/adaptive_autopilot.hpp"

extern "C" int semihost_call(int op, const void* arg);  // startup.S

namespace {

constexpr int kSysOpen = 0x01;
constexpr int kSysWrite = 0x05;
constexpr int kSysRead = 0x06;
constexpr int kSysWrite0 = 0x04;

int open_file(const char* name, std::uint32_t length, std::uint32_t mode) {
  const std::uint32_t args[3] = {static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(name)), mode,
                                 length};
  return semihost_call(kSysOpen, args);
}

/// Reads exactly `n` words; false at the end of the pipe or on an error.
bool read_words(int fd, std::uint32_t* w, int n) {
  auto* p = reinterpret_cast<unsigned char*>(w);
  std::uint32_t left = 4u * static_cast<std::uint32_t>(n);
  while (left > 0) {
    const std::uint32_t args[3] = {static_cast<std::uint32_t>(fd),
                                   static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(p)), left};
    const int not_read = semihost_call(kSysRead, args);  // the bytes not read
    if (not_read < 0 || static_cast<std::uint32_t>(not_read) >= left) return false;
    const std::uint32_t got = left - static_cast<std::uint32_t>(not_read);
    p += got;
    left -= got;
  }
  return true;
}

bool write_words(int fd, const std::uint32_t* w, int n) {
  const std::uint32_t args[3] = {static_cast<std::uint32_t>(fd),
                                 static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(w)),
                                 4u * static_cast<std::uint32_t>(n)};
  return semihost_call(kSysWrite, args) == 0;  // the bytes not written
}

void fail(const char* what) { (void)semihost_call(kSysWrite0, what); }

using Fixed = rcac::vehicle::Autopilot<float>;
using Adaptive = rcac::vehicle::AdaptiveAutopilot<float>;

struct Tick {
  rcac::vehicle::Estimate<float> est;
  rcac::vehicle::TrajectorySetpoint<float> sp;
  rcac::vehicle::RotorCommand<float> rotors = rcac::vehicle::RotorCommand<float>::Zero();
};

// Static, not on the stack: nothing here allocates. Word-aligned for kDump/kRestore.
alignas(8) Fixed g_fixed;
alignas(8) Adaptive g_adaptive;
rcac::vehicle::AutopilotParams<float> g_ap;
rcac::vehicle::AdaptiveParams<float> g_ad;
std::uint32_t g_config[rcac_pil::kMaxConfigWords];

}  // namespace

using StepFn = void (*)(Tick&);

// The measured calls. Without a log, as the flight stack calls the autopilot (and as the
// micro-benchmark kernel_autopilot_f does).
extern "C" __attribute__((noinline)) void pil_step_fixed(Tick& t) { t.rotors = g_fixed.step(t.est, t.sp, nullptr); }
extern "C" __attribute__((noinline)) void pil_step_adaptive(Tick& t) {
  t.rotors = g_adaptive.step(t.est, t.sp, nullptr);
}
extern "C" __attribute__((noinline)) void pil_step_empty(Tick&) { asm volatile("" ::: "memory"); }

/// The timed window (the name profile_trace.py looks for): SysTick, call, SysTick; the 24-bit
/// down-counter's difference modulo 2^24 (a tick of the autopilot is far below its 655,360
/// instructions at 25.6 counts per instruction).
extern "C" __attribute__((noinline)) std::uint32_t timed_call(StepFn fn, Tick& t) {
  const std::uint32_t t0 = rcac_systick::cvr();
  fn(t);
  const std::uint32_t t1 = rcac_systick::cvr();
  return rcac_systick::elapsed(t0, t1);
}

int main() {
  rcac_systick::start();

  static const char in_name[] = "pil.in";
  static const char out_name[] = "pil.out";
  // The host opens pil.in for writing first, then pil.out for reading: the same order here (a
  // pipe's open blocks until its other end is opened).
  const int in = open_file(in_name, sizeof in_name - 1, 1u);     // "rb"
  const int out = open_file(out_name, sizeof out_name - 1, 5u);  // "wb"
  if (in < 0 || out < 0) {
    fail("PIL: cannot open pil.in / pil.out\n");
    return 1;
  }

  std::uint32_t head[3];
  if (!read_words(in, head, 3) || head[0] != rcac_pil::kConfigMagic || head[1] > rcac_pil::kAdaptive ||
      head[2] > static_cast<std::uint32_t>(rcac_pil::kMaxConfigWords)) {
    fail("PIL: bad configuration header\n");
    return 1;
  }
  const bool adaptive = head[1] == rcac_pil::kAdaptive;
  const int n = static_cast<int>(head[2]);
  if (!read_words(in, g_config, n)) return 1;
  std::uint32_t status = 0;
  const int used = rcac_pil::config_words<false>(g_config, n, g_ap, adaptive ? &g_ad : nullptr);
  if (used != n) {
    status = 0xFFFFFFFFu;  // the two ends do not walk the same fields
  } else {
    // The host's order: Autopilot::configure, configure_adaptive, reset (Simulation::configure,
    // the flight's setup hook, Simulation::reset).
    rcac::ConfigError e = adaptive ? g_adaptive.configure(g_ap) : g_fixed.configure(g_ap);
    if (!e && adaptive) e = rcac::vehicle::configure_adaptive(g_adaptive, g_ad);
    if (e) status = 1u + static_cast<std::uint32_t>(e.code);
    if (adaptive) g_adaptive.reset(); else g_fixed.reset();
  }
  // Calibration: the empty call through the same window.
  Tick t;
  std::uint32_t empty = 0xFFFFFFFFu;
  for (int k = 0; k < 8; ++k) {
    const std::uint32_t c = timed_call(&pil_step_empty, t);
    empty = c < empty ? c : empty;
  }
  const std::uint32_t ready[3] = {rcac_pil::kReadyMagic, status, empty};
  if (!write_words(out, ready, 3) || status != 0) return 1;

  const StepFn step = adaptive ? &pil_step_adaptive : &pil_step_fixed;
  // The autopilot object as words (kDump, kRestore).
  void* state = adaptive ? static_cast<void*>(&g_adaptive) : static_cast<void*>(&g_fixed);
  const std::uint32_t state_words =
      static_cast<std::uint32_t>((adaptive ? sizeof g_adaptive : sizeof g_fixed) + 3u) / 4u;
  std::uint32_t w[rcac_pil::kSampleWords];
  std::uint32_t reply[rcac_pil::kReplyWords];
  for (;;) {
    if (!read_words(in, w, 1)) return 1;
    if (w[0] == rcac_pil::kEnd) return 0;
    if (w[0] == rcac_pil::kDump) {
      if (!write_words(out, &state_words, 1) ||
          !write_words(out, static_cast<const std::uint32_t*>(state), static_cast<int>(state_words)))
        return 1;
      continue;
    }
    if (w[0] == rcac_pil::kRestore) {
      std::uint32_t n_words = 0;
      if (!read_words(in, &n_words, 1) || n_words != state_words ||
          !read_words(in, static_cast<std::uint32_t*>(state), static_cast<int>(state_words))) {
        fail("PIL: bad restore\n");
        return 1;
      }
      continue;
    }
    if (w[0] != rcac_pil::kTick || !read_words(in, w + 1, rcac_pil::kSampleWords - 1)) return 1;
    rcac_pil::unpack_sample(w, t.est, t.sp);
    const std::uint32_t ticks = timed_call(step, t);
    for (int i = 0; i < 4; ++i) reply[i] = rcac_pil::bits(t.rotors[i]);
    reply[4] = ticks;
    if (!write_words(out, reply, rcac_pil::kReplyWords)) return 1;
  }
}
