// quadcopter program: PilLink (pil_link.hpp), POSIX processes and named pipes.
#include "pil_link.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "pil/pil_protocol.hpp"

namespace quadcopter {

namespace {

constexpr int kTimeoutMs = 60000;  // longest wait for one message of the image (or QEMU's start)

std::string read_all(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

PilLink::PilLink(const PilOptions& o) {
  char tmpl[] = "/tmp/rcac-pil-XXXXXX";
  if (mkdtemp(tmpl) == nullptr) throw std::runtime_error(std::string("cannot create a folder: ") + std::strerror(errno));
  dir_ = tmpl;
  if (mkfifo((dir_ + "/pil.in").c_str(), 0600) != 0 || mkfifo((dir_ + "/pil.out").c_str(), 0600) != 0)
    fail(std::string("mkfifo: ") + std::strerror(errno));
  char* elf = realpath(o.elf.c_str(), nullptr);
  if (elf == nullptr) fail(o.elf + ": " + std::strerror(errno));
  const std::string image = elf;
  std::free(elf);
  std::vector<std::string> args = {o.qemu, "-machine", o.machine, "-cpu", o.cpu, "-nographic",
                                   "-serial", "none", "-semihosting-config", "enable=on,target=native",
                                   "-icount", "shift=10,align=off,sleep=off"};
  args.insert(args.end(), {"-monitor", "none"});
  args.insert(args.end(), {"-kernel", image});
  signal(SIGPIPE, SIG_IGN);  // a QEMU that died shows as EPIPE, reported with its output
  pid_ = fork();
  if (pid_ < 0) fail(std::string("fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    if (chdir(dir_.c_str()) != 0) _exit(126);
    const int log = open("qemu.txt", O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int null = open("/dev/null", O_RDONLY);
    if (log < 0 || null < 0) _exit(126);
    dup2(null, 0);
    dup2(log, 1);
    dup2(log, 2);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "cannot run %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  // pil.in for writing: ENXIO until the image has opened its end (then pil.out, in that order).
  const auto t0 = std::chrono::steady_clock::now();
  while (in_ < 0) {
    in_ = open((dir_ + "/pil.in").c_str(), O_WRONLY | O_NONBLOCK);
    if (in_ >= 0) break;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      fail("QEMU exited before the image opened its pipes");
    }
    if (std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(kTimeoutMs))
      fail("the image did not open pil.in");
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  fcntl(in_, F_SETFL, fcntl(in_, F_GETFL) & ~O_NONBLOCK);
  // pil.out read and write: never EOF before the image has opened it; a QEMU that dies is seen by
  // receive()'s poll.
  out_ = open((dir_ + "/pil.out").c_str(), O_RDWR);
  if (out_ < 0) fail(std::string("pil.out: ") + std::strerror(errno));
}

PilLink::~PilLink() {
  if (in_ >= 0) close(in_);
  if (out_ >= 0) close(out_);
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  if (!dir_.empty()) {
    for (const char* f : {"/pil.in", "/pil.out", "/qemu.txt"}) unlink((dir_ + f).c_str());
    rmdir(dir_.c_str());
  }
}

void PilLink::fail(const std::string& what) {
  std::string msg = "PIL: " + what;
  if (!dir_.empty()) {
    const std::string q = read_all(dir_ + "/qemu.txt");
    if (!q.empty()) msg += "; QEMU's output: " + q;
  }
  throw std::runtime_error(msg);
}

void PilLink::send(const std::uint32_t* w, int n) {
  const char* p = reinterpret_cast<const char*>(w);
  std::size_t left = 4u * std::size_t(n);
  while (left > 0) {
    const ssize_t k = write(in_, p, left);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) fail(std::string("writing to the image: ") + std::strerror(errno));
    p += k;
    left -= std::size_t(k);
  }
}

void PilLink::receive(std::uint32_t* w, int n) {
  char* p = reinterpret_cast<char*>(w);
  std::size_t left = 4u * std::size_t(n);
  int waited = 0;
  while (left > 0) {
    pollfd f{out_, POLLIN, 0};
    const int r = poll(&f, 1, 100);
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        fail("QEMU exited in the middle of the run");
      }
      waited += 100;
      if (waited > kTimeoutMs) fail("no answer from the image");
      continue;
    }
    const ssize_t k = read(out_, p, left);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) fail(std::string("reading from the image: ") + std::strerror(errno));
    p += k;
    left -= std::size_t(k);
  }
}

std::uint32_t PilLink::configure(std::uint32_t controller, const std::vector<std::uint32_t>& words) {
  const std::uint32_t head[3] = {rcac_pil::kConfigMagic, controller, std::uint32_t(words.size())};
  send(head, 3);
  send(words.data(), int(words.size()));
  std::uint32_t ready[3];
  receive(ready, 3);
  if (ready[0] != rcac_pil::kReadyMagic) fail("the image's answer to the configuration is not REDY");
  if (ready[1] == 0xFFFFFFFFu) fail("the image read another number of configuration words than sent");
  if (ready[1] != 0) fail("the image's configure() rejected the configuration (error code " + std::to_string(ready[1] - 1) + ")");
  return ready[2];
}

void PilLink::exchange(const std::uint32_t* sample, std::uint32_t* reply) {
  send(sample, rcac_pil::kSampleWords);
  receive(reply, rcac_pil::kReplyWords);
}

void PilLink::finish() {
  const std::uint32_t end = rcac_pil::kEnd;
  send(&end, 1);
  int status = 0;
  if (waitpid(pid_, &status, 0) != pid_) fail("waitpid");
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) fail("the image ended with a failure");
}

std::vector<std::uint32_t> PilLink::dump() {
  const std::uint32_t op = rcac_pil::kDump;
  send(&op, 1);
  std::uint32_t n = 0;
  receive(&n, 1);
  if (n > (1u << 20)) fail("the image's state is implausibly large");
  std::vector<std::uint32_t> w(n);
  receive(w.data(), int(n));
  return w;
}

}  // namespace quadcopter
