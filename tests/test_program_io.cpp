// The programs (quadcopter, rcac-replay, siso) as a user meets them: what a refused, failed or
// interrupted run leaves on disk, the limits of their numeric flags, the exit status of a flight
// that does not complete, their help, and the replay's status column, counts and bounded memory.
// Wiring (program paths, build order): tests/program_io.cmake.
#include <catch2/catch.hpp>

#if defined(QUADCOPTER_PROGRAM) && defined(RCAC_REPLAY_PATH) && defined(SISO_PROGRAM)

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "experiment.hpp"
#include "program_scratch.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path& scratch() { return rcac_test::scratch_dir("rcac_io_test_"); }

fs::path fresh(const std::string& name) {
  const fs::path d = scratch() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using rcac_test::slurp;

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

struct Result {
  int status = -1;
  bool signalled = false;
  std::string out, err;
};

// Runs `program args` in `dir` through the shell (so `args` may hold redirections and pipes).
Result run_in(const fs::path& dir, const std::string& program, const std::string& args,
              const std::string& prefix = "") {
  const fs::path out = scratch() / "stdout", err = scratch() / "stderr";
  const std::string cmd = "cd '" + dir.string() + "' && " + prefix + "'" + program + "' " + args +
                          " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int raw = std::system(cmd.c_str());
  Result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

Result quad(const fs::path& dir, const std::string& args) {
  return run_in(dir, QUADCOPTER_PROGRAM, args);
}

}  // namespace

TEST_CASE("quadcopter fly: a refused flight leaves an existing --log/--summary as it was and "
          "creates none",
          "[program_io]") {
  const fs::path d = fresh("refused");
  for (const char* bad : {"--rate 333", "--order 7", "--gust-tau 0", "--step pitch:2"}) {
    INFO(bad);
    std::ofstream(d / "keep.csv") << "precious\n";
    std::ofstream(d / "keep.json") << "{}\n";
    const Result r = quad(d, std::string(bad) + " --duration 1 --log keep.csv --summary keep.json");
    CHECK(r.status == 2);
    CHECK(slurp(d / "keep.csv") == "precious\n");
    CHECK(slurp(d / "keep.json") == "{}\n");
    const Result n = quad(d, std::string(bad) + " --duration 1 --log new.csv --summary new.json");
    CHECK(n.status == 2);
    CHECK(listing(d) == std::vector<std::string>{"keep.csv", "keep.json"});  // no temporaries
  }
  // A folder is not a file: refused before flying.
  fs::create_directories(d / "folder");
  const Result f = quad(d, "--duration 1 --log folder");
  CHECK(f.status == 2);
  CHECK(f.err.find("--log") != std::string::npos);
}

TEST_CASE("quadcopter fly: a FIFO (or a device) as --summary is written, not replaced",
          "[program_io]") {
  // The outputs are written to a temporary file renamed onto the destination; renaming onto a
  // FIFO or a device such as /dev/null would replace it with a plain file. Tried on a FIFO, which
  // needs no privileges and shows the same thing.
  const fs::path d = fresh("fifo");
  const fs::path pipe = d / "pipe", got = d / "got.json";
  REQUIRE(std::system(("mkfifo '" + pipe.string() + "'").c_str()) == 0);
  const std::string cmd = "cat '" + pipe.string() + "' > '" + got.string() + "' & '" +
                          std::string(QUADCOPTER_PROGRAM) + "' --duration 1 -q --summary '" +
                          pipe.string() + "'; s=$?; wait; exit $s";
  const int raw = std::system(cmd.c_str());
  CHECK((WIFEXITED(raw) && WEXITSTATUS(raw) == 0));
  CHECK(fs::is_fifo(pipe));
  CHECK(slurp(got).find("\"J_r\"") != std::string::npos);
  CHECK(listing(d) == std::vector<std::string>{"got.json", "pipe"});  // no temporaries
}

TEST_CASE("quadcopter fly: an interrupted flight leaves the existing log whole", "[program_io]") {
  const fs::path d = fresh("interrupted");
  std::ofstream(d / "keep.csv") << "precious\n";
  // 3000 s flies for seconds; SIGINT after 0.5 s stops it mid-flight.
  const Result r = run_in(d, QUADCOPTER_PROGRAM, "--duration 3000 --log keep.csv -q",
                          "timeout -s INT 0.5 ");
  CHECK(r.status != 0);
  CHECK(slurp(d / "keep.csv") == "precious\n");
  CHECK(listing(d) == std::vector<std::string>{"keep.csv"});
  // A flight that succeeds replaces it.
  REQUIRE(quad(d, "--duration 1 --log keep.csv -q").status == 0);
  CHECK(slurp(d / "keep.csv").rfind("t,", 0) == 0);
}

TEST_CASE("quadcopter: durations beyond the documented maximum and negative seeds are usage errors",
          "[program_io]") {
  const fs::path d = fresh("limits");
  for (const char* v : {"1e308", "1e12", "10801", "inf", "nan", "0"}) {
    INFO(v);
    const Result f = quad(d, std::string("--duration ") + v + " -q");
    CHECK(f.status == 2);
    CHECK(f.err.find("--duration") != std::string::npos);
    const Result e = quad(d, std::string("experiment --out res --duration ") + v);
    CHECK(e.status == 2);
    CHECK(e.err.find("--duration") != std::string::npos);
    CHECK_FALSE(fs::exists(d / "res"));  // validated before the folder is made
  }
  const Result s = quad(d, "--seed -1 --duration 1 -q");
  CHECK(s.status == 2);
  CHECK(s.err.find("--seed") != std::string::npos);
  for (const char* bad : {"--seeds 0", "--seeds 2.5", "--threads 1e308", "--log-every -1"}) {
    INFO(bad);
    CHECK(quad(d, std::string("experiment --out res ") + bad).status == 2);
  }
}

TEST_CASE("quadcopter experiment: --out naming an existing file fails and writes nothing",
          "[program_io]") {
  const fs::path d = fresh("out_file");
  std::ofstream(d / "existing.txt") << "precious\n";
  const Result r = quad(d, "experiment --out existing.txt --duration 1 --seeds 1 --alpha 1");
  CHECK(r.status == 2);
  CHECK(r.out.empty());
  CHECK(r.err.find("--out") != std::string::npos);
  CHECK(slurp(d / "existing.txt") == "precious\n");
  CHECK(listing(d) == std::vector<std::string>{"existing.txt"});
}

TEST_CASE("quadcopter experiment: reports every run on stderr and writes whole files",
          "[program_io]") {
  const fs::path d = fresh("experiment");
  const Result r = quad(d, "experiment --out res --duration 1 --seeds 1 --alpha 1 --threads 2");
  REQUIRE(r.status == 0);
  for (const char* name : {"fixed_a1.00_s1", "adaptive-n3_a1.00_s1"}) {
    INFO(name);
    CHECK(r.err.find(std::string(name)) != std::string::npos);
  }
  const std::string n = std::to_string(quadcopter::experiment::kNumConfigs);
  CHECK(r.err.find("run " + n + "/" + n) != std::string::npos);  // not a terminal: a line per run
  const auto files = listing(d / "res");
  // a log and a spectrum per run, summary.json, summary.md, runs.json; no temporaries
  CHECK(files.size() == 2 * std::size_t(quadcopter::experiment::kNumConfigs) + 3);
  for (const auto& f : files) CHECK(f.find(".tmp-") == std::string::npos);
}

TEST_CASE("quadcopter: a flight that does not complete says so and exits 3 unless allowed",
          "[program_io]") {
  const fs::path d = fresh("incomplete");
  // alpha 0: no fixed-gain feedback at all; the feedforward alone flies the vehicle away (it ends
  // ~137 m from the mission's end point).
  const Result r = quad(d, "--alpha 0 --no-noise --summary s.json");
  CHECK(r.status == 3);
  CHECK(r.out.find("MISSION FAILED") != std::string::npos);
  CHECK(r.err.find("--allow-incomplete") != std::string::npos);
  const std::string s = slurp(d / "s.json");  // still written: the user can see why
  CHECK(s.find("\"status\": \"failed\"") != std::string::npos);
  CHECK(s.find("\"failure\"") != std::string::npos);
  const Result a = quad(d, "--alpha 0 --no-noise --allow-incomplete -q");
  CHECK(a.status == 0);
  // Truncating the mission with --duration is what the user asked for: not a failure.
  const Result t = quad(d, "--duration 2 --summary t.json -q");
  CHECK(t.status == 0);
  CHECK(slurp(d / "t.json").find("\"status\": \"truncated\"") != std::string::npos);
}

TEST_CASE("quadcopter: --help lists both subcommands, experiment --help describes every option",
          "[program_io]") {
  const fs::path d = fresh("help");
  const Result top = quad(d, "--help");
  CHECK(top.status == 0);
  CHECK(top.out.find("experiment") != std::string::npos);
  CHECK(top.out.find("--allow-incomplete") != std::string::npos);
  const Result e = quad(d, "experiment --help");
  CHECK(e.status == 0);
  for (const char* flag : {"--out", "--alpha", "--seeds", "--duration", "--gyro-noise",
                           "--hf-cutoff", "--threads", "--log-every", "--rate-p0", "--n1-s",
                           "--n2-s1", "--n2-a", "--n3-s1", "--n3-s2", "--log-seeds", "--sigma-mod",
                           "--e-mod", "--box", "--cov-max", "--gyro-cutoff", "--gyro-notch",
                           "--latency"}) {
    INFO(flag);
    const auto at = e.out.find(std::string("  ") + flag + " ");
    REQUIRE(at != std::string::npos);
    const std::string line = e.out.substr(at, e.out.find('\n', at) - at);
    CHECK(line.size() > 30);  // a description, not a bare flag
    if (std::string(flag) != "--out")  // a default: CLI11's "=VALUE", or said in the text
      CHECK((line.find('=') != std::string::npos || line.find("(default") != std::string::npos));
  }
  for (const char* flag : {"--rcac-config", "--shard", "--merge"})  // described over two lines
    CHECK(e.out.find(std::string("  ") + flag + " ") != std::string::npos);
}

TEST_CASE("siso: --help is help, a non-finite alpha is refused", "[program_io]") {
  const fs::path d = fresh("siso");
  const Result h = run_in(d, SISO_PROGRAM, "--help");
  CHECK(h.status == 0);
  CHECK(h.out.find("usage: siso") != std::string::npos);
  for (const char* bad : {"inf", "nan", "-1", "abc"}) {
    INFO(bad);
    const Result r = run_in(d, SISO_PROGRAM, bad);
    CHECK(r.status == 2);
    CHECK(r.err.find("alpha") != std::string::npos);
  }
}

TEST_CASE("rcac-replay: status column, rejected-row count, n1..n3 names, bad --warmup and a folder",
          "[program_io]") {
  const fs::path d = fresh("replay");
  std::ofstream(d / "log.csv") << "z,phi_0,u_prev\n0.5,1,0\n0.4,1,0.1\nnan,1,0.2\n0.2,1,0.1\n0.3,1,0.1\n";
  const Result r = run_in(d, RCAC_REPLAY_PATH, "--filter=-1 log.csv");
  REQUIRE(r.status == 0);
  std::istringstream out(r.out);
  std::string line;
  std::vector<std::string> status;
  std::getline(out, line);
  CHECK(line == "u,theta_0,status");
  while (std::getline(out, line)) status.push_back(line.substr(line.rfind(',') + 1));
  // warm-up of n_f = 1 step, an update, the NaN row held, a restart after the gap, an update.
  CHECK(status == std::vector<std::string>{"warming_up", "updated", "non_finite_input",
                                           "warming_up", "updated"});
  CHECK(r.err.find("5 rows, 1 rejected") != std::string::npos);

  // The quadcopter program's deadzone names give the same output as the replay's own.
  for (const auto& [mine, theirs] : {std::pair<const char*, const char*>{"n1", "hard"},
                                     {"n2", "cubic"}, {"n3", "smooth"}}) {
    INFO(mine);
    const Result a = run_in(d, RCAC_REPLAY_PATH, std::string("--filter=-1 --dz-s 0.35 --dz-s1 0.35 --dz-s2 0.6 --deadzone ") + mine + " log.csv");
    const Result b = run_in(d, RCAC_REPLAY_PATH, std::string("--filter=-1 --dz-s 0.35 --dz-s1 0.35 --dz-s2 0.6 --deadzone ") + theirs + " log.csv");
    CHECK(a.status == 0);
    CHECK(a.out == b.out);
    CHECK(a.out != r.out);
  }
  const Result w = run_in(d, RCAC_REPLAY_PATH, "--filter=-1 --warmup -5 log.csv");
  CHECK(w.status == 2);
  CHECK(w.err.find("--warmup") != std::string::npos);
  const Result f = run_in(d, RCAC_REPLAY_PATH, "--filter=-1 .");
  CHECK(f.status == 2);
  CHECK(f.err.find("folder") != std::string::npos);
  // A replay that fails on a bad row leaves an existing --output as it was.
  std::ofstream(d / "bad.csv") << "z,phi_0,u_prev\n1,1,0\n1,abc,0\n";
  std::ofstream(d / "keep.csv") << "precious\n";
  const Result b = run_in(d, RCAC_REPLAY_PATH, "--filter=-1 -o keep.csv bad.csv");
  CHECK(b.status == 2);
  CHECK(slurp(d / "keep.csv") == "precious\n");
  const Result help = run_in(d, RCAC_REPLAY_PATH, "--help");
  CHECK(help.out.find("INPUT columns") != std::string::npos);
  CHECK(help.out.find("OUTPUT columns") != std::string::npos);
}

TEST_CASE("rcac-replay streams: a log far larger than its memory limit replays", "[program_io]") {
  // 2.5 million rows (~50 MB of text, ~200 MB as the per-row vectors of a tool that loads the
  // whole log) from stdin, under a 64 MB address-space limit: only a streaming replay fits.
  const fs::path d = fresh("stream");
  const std::string cmd = "cd '" + d.string() + "' && { echo z,phi_0,phi_1,u_prev; yes 0.25,1,-0.5,0.1 | "
                          "head -n 2500000; } | (ulimit -v 65536; '" + RCAC_REPLAY_PATH +
                          "' --filter=-1 --output out.csv - 2>err.txt)";
  const int raw = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(raw));
  CHECK(WEXITSTATUS(raw) == 0);
  CHECK(slurp(d / "err.txt").find("2500000 rows") != std::string::npos);
  CHECK(fs::file_size(d / "out.csv") > 2500000u * 10u);
}

#endif
