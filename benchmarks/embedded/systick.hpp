// The ARMv7-M SysTick timer as the bare-metal images use it to count instructions under QEMU's
// -icount (harness.cpp, pil/pil.cpp; docs/benchmarks.md): a 24-bit down-counter from the processor
// clock, read before and after the timed call.
#pragma once

#include <cstdint>

namespace rcac_systick {

// The registers (ARMv7-M System Control Space).
inline volatile std::uint32_t& csr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E010u); }
inline volatile std::uint32_t& rvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E014u); }
inline volatile std::uint32_t& cvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E018u); }

/// Free-running over the full 24 bits: enabled, processor clock, no interrupt.
inline void start() {
  rvr() = 0x00FFFFFFu;
  cvr() = 0u;
  csr() = 0x5u;
}

/// The counts from reading t0 to reading t1 (a down-counter: the difference modulo 2^24).
inline std::uint32_t elapsed(std::uint32_t t0, std::uint32_t t1) { return (t0 - t1) & 0x00FFFFFFu; }

}  // namespace rcac_systick
