// quadcopter program: the host's end of a processor-in-the-loop flight (`quadcopter fly --pil ELF`;
// docs/benchmarks.md "Processor in the loop"). PilLink starts qemu-system-arm on the PIL image
// (benchmarks/embedded/pil/pil.cpp) in a fresh folder holding two named pipes, pil.in and pil.out,
// which the image opens through semihosting, and exchanges the words of
// benchmarks/embedded/pil/pil_protocol.hpp with it. With a replay tick it also writes the input
// stream that replays that one tick alone (the configuration, the image's autopilot state before
// the tick, the tick's sample): scripts/pil.sh runs it under QEMU's execution log for llvm-mca's
// cycle estimate of the tick. (QEMU's monitor cannot switch the log on mid-flight: a semihosting
// read that waits for the host holds QEMU's main lock.)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace quadcopter {

struct PilOptions {
  std::string elf;                       ///< the PIL image; "": no PIL flight
  std::string machine = "mps2-an500";    ///< QEMU -machine (RCAC_QEMU_MACHINE of the toolchain file)
  std::string cpu = "cortex-m7";         ///< QEMU -cpu (RCAC_QEMU_CPU)
  std::string qemu = "qemu-system-arm";  ///< the emulator
  std::string ticks;                     ///< per-tick CSV (pil_ticks_columns()); "": none
  long replay_tick = -1;                 ///< tick whose replay stream is written; -1: none
  std::string replay;                    ///< the replay stream's file (with replay_tick)
};

/// One running image. Every failure (QEMU missing or exiting, a pipe error, a message the
/// protocol does not expect) throws std::runtime_error with what happened and QEMU's output.
class PilLink {
 public:
  explicit PilLink(const PilOptions& o);
  ~PilLink();
  PilLink(const PilLink&) = delete;
  PilLink& operator=(const PilLink&) = delete;

  /// Sends the configuration words (after the header) and waits for the image's answer; returns
  /// the calibration (SysTick ticks of the empty call). Throws if the image rejected it.
  std::uint32_t configure(std::uint32_t controller, const std::vector<std::uint32_t>& words);
  /// One tick: sends kSampleWords words, receives kReplyWords.
  void exchange(const std::uint32_t* sample, std::uint32_t* reply);
  /// Ends the run (kEnd) and waits for QEMU to exit with status 0.
  void finish();
  /// The image's autopilot object as words (kDump).
  std::vector<std::uint32_t> dump();

 private:
  void send(const std::uint32_t* w, int n);
  void receive(std::uint32_t* w, int n);
  [[noreturn]] void fail(const std::string& what);
  std::string dir_;
  int pid_ = -1;
  int in_ = -1;       // host -> image
  int out_ = -1;  // image -> host
};

}  // namespace quadcopter
