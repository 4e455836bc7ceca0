// Bare-metal Cortex-M harness: runs every kernel of ../suite.hpp under QEMU and counts the
// instructions of each call from SysTick under -icount shift=10,align=off,sleep=off (docs/benchmarks.md):
// virtual time advances 2^10 ns per instruction and SysTick, clocked from the 25 MHz CPU clock, by
// 25.6 ticks per instruction. Every call goes through the same non-inlined timed_call(); the ticks of
// an empty call (kernel_empty) are subtracted. Output, one line per case, over semihosting:
//   RESULT <kernel> <impl> <scalar> <n_theta> <form> <variant|-> <flops> <symbol> <calls>
//          <instructions x10> <min x10> <max x10> <stack bytes> <ok>
// and a final "END <failures>". main returns non-zero if any case failed its check.
#include <cstdint>

#include "suite.hpp"
#include "systick.hpp"

#ifndef RCAC_TARGET_NAME
#define RCAC_TARGET_NAME "cortex-m"
#endif

extern "C" int semihost_call(int op, const void* arg);  // startup.S

namespace {

// ---- output without stdio (so that nothing in the image needs a heap) ----
struct Line {
  char buf[320];
  int n = 0;
  Line& s(const char* p) {
    while (*p != '\0' && n < 300) buf[n++] = *p++;
    return *this;
  }
  Line& i(std::int64_t v) {
    char tmp[24];
    int k = 0;
    const bool neg = v < 0;
    std::uint64_t u = neg ? static_cast<std::uint64_t>(-v) : static_cast<std::uint64_t>(v);
    do {
      tmp[k++] = static_cast<char>('0' + static_cast<int>(u % 10u));
      u /= 10u;
    } while (u != 0u);
    if (neg) tmp[k++] = '-';
    while (k > 0 && n < 300) buf[n++] = tmp[--k];
    return *this;
  }
  Line& sp() { return s(" "); }
  void end() {
    buf[n++] = '\n';
    buf[n] = '\0';
    (void)semihost_call(0x04, buf);  // SYS_WRITE0
    n = 0;
  }
};

constexpr int kCalls = 32;                 // timed calls per case
constexpr std::uint32_t kPaintWords = 4096;  // 16 KiB painted below the stack pointer
constexpr std::uint32_t kPattern = 0xA5C3E1F0u;

}  // namespace

/// The timed region, identical for every kernel: read SysTick, call, read SysTick (a 24-bit
/// down-counter: the difference modulo 2^24).
extern "C" RCAC_BENCH_NOINLINE std::uint32_t timed_call(rcac_bench::KernelFn fn, void* s, const void* in,
                                                        void* out) {
  const std::uint32_t t0 = rcac_systick::cvr();
  fn(s, in, out);
  const std::uint32_t t1 = rcac_systick::cvr();
  return rcac_systick::elapsed(t0, t1);
}

/// Fills the stack below this (leaf) function's frame with a pattern; returns the top of the painted
/// area. Volatile stores: no memset, which would itself use the stack.
extern "C" RCAC_BENCH_NOINLINE std::uintptr_t paint_stack() {
  std::uintptr_t sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  volatile std::uint32_t* top = reinterpret_cast<volatile std::uint32_t*>((sp - 64u) & ~std::uintptr_t{7});
  for (std::uint32_t k = 1; k <= kPaintWords; ++k) top[-static_cast<std::int32_t>(k)] = kPattern;
  return reinterpret_cast<std::uintptr_t>(top);
}

/// Bytes below `top` that were written since paint_stack().
extern "C" RCAC_BENCH_NOINLINE std::uint32_t stack_depth(std::uintptr_t top) {
  volatile std::uint32_t* t = reinterpret_cast<volatile std::uint32_t*>(top);
  std::uint32_t k = kPaintWords;
  while (k > 0 && t[-static_cast<std::int32_t>(k)] == kPattern) --k;
  return 4u * k;
}

/// 100 instructions more than kernel_empty: checks the ticks-per-instruction scale (CHECK line).
extern "C" RCAC_BENCH_NOINLINE void kernel_nop100(void*, const void*, void*) {
  asm volatile(".rept 100\n\tnop\n\t.endr" ::: "memory");
}

namespace {

struct TickTimer {
  std::uint64_t total = 0;
  std::uint32_t min = 0xFFFFFFFFu;
  std::uint32_t max = 0;
  void call(rcac_bench::KernelFn fn, void* s, const void* in, void* out) {
    const std::uint32_t t = timed_call(fn, s, in, out);
    total += t;
    min = t < min ? t : min;
    max = t > max ? t : max;
  }
};

// Instructions ×10 from ticks: (ticks − calibration)/25.6, i.e. ×100/256.
std::int64_t instr_x10(std::int64_t ticks_times_calls, std::int64_t calls) {
  const std::int64_t num = ticks_times_calls * 100;
  const std::int64_t den = 256 * calls;
  return (num + (num >= 0 ? den / 2 : -den / 2)) / den;
}

struct Runner {
  // Calibration: the empty call, per call (ticks ×kCalls to keep integers exact) and its stack.
  std::int64_t empty_total = 0;
  std::uint32_t empty_stack = 0;
  int failures = 0;

  template <class Case>
  void operator()(Case& c) {
    TickTimer t;
    const std::uintptr_t top = paint_stack();
    const bool ok = rcac_bench::run_case(c, t, kCalls);
    const std::uint32_t depth = stack_depth(top);
    const auto& i = c.info;
    const std::int64_t total = static_cast<std::int64_t>(t.total) - empty_total;
    const std::int64_t mn = static_cast<std::int64_t>(t.min) * kCalls - empty_total;
    const std::int64_t mx = static_cast<std::int64_t>(t.max) * kCalls - empty_total;
    const std::int64_t stack = static_cast<std::int64_t>(depth) - static_cast<std::int64_t>(empty_stack);
    Line l;
    l.s("RESULT ").s(i.kernel).sp().s(i.impl).sp().s(i.scalar).sp().i(i.n_theta).sp().s(i.form).sp();
    l.s(i.variant[0] != '\0' ? i.variant : "-").sp().i(i.flops).sp().s(i.symbol).sp().i(kCalls).sp();
    l.i(instr_x10(total, kCalls)).sp().i(instr_x10(mn, kCalls)).sp().i(instr_x10(mx, kCalls)).sp();
    l.i(stack).sp().i(ok ? 1 : 0).end();
    if (!ok) ++failures;
  }
};

}  // namespace

int main() {
  rcac_systick::start();

  Line l;
  l.s("BEGIN ").s(RCAC_TARGET_NAME).end();

  Runner r;
  {
    rcac_bench::RcacCase<float, 3> empty;
    empty.init(&kernel_empty, "kernel_empty", true, false);
    TickTimer t;
    const std::uintptr_t top = paint_stack();
    (void)rcac_bench::run_case(empty, t, kCalls);
    r.empty_stack = stack_depth(top);
    r.empty_total = static_cast<std::int64_t>(t.total);
    l.s("CALIBRATION ticks_per_empty_call_x").i(kCalls).sp().i(r.empty_total).sp().s("min ").i(t.min).s(" max ").i(t.max);
    l.end();
    // The scale check: 100 known instructions must read as 100.0 per call.
    TickTimer n;
    for (int k = 0; k < kCalls; ++k) n.call(&kernel_nop100, nullptr, nullptr, nullptr);
    const std::int64_t nop = instr_x10(static_cast<std::int64_t>(n.total) - r.empty_total, kCalls);
    l.s("CHECK nop100_x10 ").i(nop).s(nop == 1000 ? " ok" : " FAILED").end();
    if (nop != 1000) ++r.failures;
  }
  rcac_bench::SuiteOptions opt;
  opt.rcac_double = RCAC_BENCH_DOUBLE_ON_TARGET;
  rcac_bench::for_each_case(r, opt);
  l.s("END ").i(r.failures).end();
  return r.failures == 0 ? 0 : 1;
}
