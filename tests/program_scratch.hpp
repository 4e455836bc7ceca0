// Helpers of the tests that run the programs as processes: a scratch folder per test process
// (CTest runs test cases as parallel processes) removed when the process ends, and file reading.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

namespace rcac_test {

/// The scratch folder `<tmp>/<prefix><pid>`, created on first use and removed at exit.
inline const std::filesystem::path& scratch_dir(const std::string& prefix) {
  struct Dir {
    std::filesystem::path p;
    explicit Dir(const std::string& pre)
        : p(std::filesystem::temp_directory_path() / (pre + std::to_string(::getpid()))) {
      std::filesystem::create_directories(p);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(p, ec);
    }
    Dir(const Dir&) = delete;
    Dir& operator=(const Dir&) = delete;
  };
  static const Dir d(prefix);
  return d.p;
}

/// The whole content of a file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace rcac_test
