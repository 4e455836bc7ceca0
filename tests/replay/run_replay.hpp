// Runs rcac-replay (RCAC_REPLAY_PATH) as a program for the replay tests: exit status, stdout, stderr.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace rcac_test {

struct Run {
  int status;
  std::string out;
  std::string err;
};

/// A per-process temporary path for a test file.
inline std::string temp_path(const std::string& name) {
  return "/tmp/rcac_replay_test_" + std::to_string(getpid()) + "_" + name;
}

inline Run run(const std::string& args) {
  const std::string out = temp_path("out.txt");
  const std::string err = temp_path("err.txt");
  const std::string cmd = std::string(RCAC_REPLAY_PATH) + " " + args + " >" + out + " 2>" + err;
  const int raw = std::system(cmd.c_str());
  Run r{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, "", ""};
  std::ifstream o(out), e(err);
  std::stringstream so, se;
  so << o.rdbuf();
  se << e.rdbuf();
  r.out = so.str();
  r.err = se.str();
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

}  // namespace rcac_test
