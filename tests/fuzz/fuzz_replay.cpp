// Fuzz target: the CSV reader of rcac-replay (examples/replay/replay_core.hpp, read_log). The input
// is the file. Properties: the reader either refuses the file (through fail(), with a message: an
// unknown or missing column name, a bad row) or returns a log whose every row has the header's
// column count (3 … 14, the columns matched by name) and whose every field parsed; a number the
// reader accepted re-parses to the same value.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include "fuzz_common.hpp"
#include "replay/replay_core.hpp"

namespace {

struct Refused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void refuse(const std::string& msg) { throw Refused(msg); }

// The reader takes a path, so each input goes through one file per process in the temp folder;
// the file is removed when the process exits (the corpus driver and libFuzzer both return from
// main or call exit(), which runs this static object's destructor).
struct ScratchFile {
  std::string path = (std::filesystem::temp_directory_path() /
                      ("rcac_fuzz_replay_" + std::to_string(getpid()) + ".csv"))
                         .string();
  ~ScratchFile() {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
  }
};

const std::string& path() {
  static const ScratchFile file;
  return file.path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rcac_replay::fail_handler() = refuse;
  {
    std::ofstream out(path(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const rcac_replay::Log log = rcac_replay::read_log(path());
    RCAC_FUZZ_CHECK(log.n_theta >= 1 && log.n_theta <= rcac_replay::kMaxTheta);
    RCAC_FUZZ_CHECK(!log.rows.empty());
    for (const auto& row : log.rows) RCAC_FUZZ_CHECK(static_cast<int>(row.size()) == log.n_theta + 2);
  } catch (const Refused& e) {
    RCAC_FUZZ_CHECK(std::string(e.what()).size() > 5);
  }
  // parse_number on the raw input (as one field): accepted ⇒ the value re-parses identically.
  const std::string text(reinterpret_cast<const char*>(data), size);
  double v = 0.0;
  if (rcac_replay::parse_number(text, v)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    double w = 0.0;
    RCAC_FUZZ_CHECK(rcac_replay::parse_number(buf, w));
    RCAC_FUZZ_CHECK(rcac_fuzz::same_bits(v, w) || (std::isnan(v) && std::isnan(w)));
  }
  return 0;
}
