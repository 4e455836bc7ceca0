// Output files of the example programs (quadcopter, rcac-replay): written to a temporary file in
// the destination's folder and renamed over the destination only when the whole output has been
// written, so that a failed, rejected or interrupted run never empties or half-writes a file the
// user already has, and leaves no partial file under a new name.
//
//   OutputFile f(path);        // creates PATH.tmp-XXXXXX next to PATH (throws if it cannot)
//   std::fputs("...", f.get());
//   f.commit();                // flush, close, rename onto PATH (throws on a write error)
//   // destroyed without commit(): the temporary file is removed, PATH untouched
//
// SIGINT, SIGTERM and SIGHUP remove every temporary file still open, then end the program with
// that signal as before; so does std::exit(). The destination must not be a folder; "-" is not handled here.
// A destination that exists and is not a regular file (/dev/null, /dev/stdout, a FIFO, a terminal)
// is written directly: renaming onto it would replace the device or pipe with a plain file (as
// root, /dev/null itself), and there is no file content there to protect.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <streambuf>
#include <string>

namespace rcac_examples {

namespace detail {

// Temporary files to remove on a signal: fixed slots of fixed size, so that the handler only
// reads plain memory and calls unlink() (async-signal-safe).
inline constexpr std::size_t kSlots = 64;
inline constexpr std::size_t kPathMax = 4096;
struct TempRegistry {
  std::array<std::array<char, kPathMax>, kSlots> path{};
  std::array<volatile std::sig_atomic_t, kSlots> used{};
  std::mutex mu;
};
inline TempRegistry& registry() {
  static TempRegistry r;
  return r;
}

extern "C" inline void remove_temporaries() {
  TempRegistry& r = registry();
  for (std::size_t i = 0; i < kSlots; ++i)
    if (r.used[i] != 0) ::unlink(r.path[i].data());
}

extern "C" inline void remove_temporaries_and_reraise(int sig) {
  remove_temporaries();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// Signals, and std::exit() (the programs' usage errors exit without unwinding main's locals).
inline void install_handlers() {
  static const bool installed = [] {
    registry();  // constructed before the atexit registration, so destroyed after it runs
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, remove_temporaries_and_reraise);
    std::atexit(remove_temporaries);
    return true;
  }();
  static_cast<void>(installed);
}

inline int add_temporary(const std::string& p) {
  install_handlers();
  TempRegistry& r = registry();
  if (p.size() + 1 > kPathMax) return -1;
  std::lock_guard<std::mutex> lock(r.mu);
  for (std::size_t i = 0; i < kSlots; ++i)
    if (r.used[i] == 0) {
      std::memcpy(r.path[i].data(), p.c_str(), p.size() + 1);
      r.used[i] = 1;
      return static_cast<int>(i);
    }
  return -1;  // more than kSlots at once: still removed on every ordinary failure path
}

inline void drop_temporary(int slot) {
  if (slot < 0) return;
  TempRegistry& r = registry();
  std::lock_guard<std::mutex> lock(r.mu);
  r.used[static_cast<std::size_t>(slot)] = 0;
}

}  // namespace detail

/// True when `path` names an existing folder (an output that can never be a file).
inline bool is_directory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

/// True when `path` exists (following links) and is neither a regular file nor a folder: a
/// device, a FIFO or a socket.
inline bool is_special_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
}

class OutputFile {
 public:
  explicit OutputFile(std::string path) : path_(std::move(path)) {
    if (path_.empty()) throw std::runtime_error("empty file name");
    if (is_directory(path_)) throw std::runtime_error(path_ + " is a folder, not a file");
    if (is_special_file(path_)) {
      file_ = std::fopen(path_.c_str(), "wb");
      if (file_ == nullptr)
        throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
      return;
    }
    temp_ = path_ + ".tmp-XXXXXX";
    const int fd = ::mkstemp(&temp_[0]);
    if (fd < 0)
      throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
    slot_ = detail::add_temporary(temp_);
    // mkstemp makes the file 0600; an output should get the usual mode (0666 less the umask).
    const mode_t mask = ::umask(0);
    ::umask(mask);
    static_cast<void>(::fchmod(fd, 0666 & ~mask));
    file_ = ::fdopen(fd, "wb");
    if (file_ == nullptr) {
      ::close(fd);
      discard();
      throw std::runtime_error("cannot write " + path_);
    }
  }
  ~OutputFile() { discard(); }
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::FILE* get() const { return file_; }
  const std::string& path() const { return path_; }

  /// Flushes, closes and renames the temporary file onto path(); throws on any error (and then
  /// removes the temporary file, leaving path() as it was).
  void commit() {
    if (file_ == nullptr) throw std::runtime_error(path_ + ": already closed");
    const bool written = std::fflush(file_) == 0 && std::ferror(file_) == 0;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!written || !closed) {
      discard();
      throw std::runtime_error("write error on " + path_);
    }
    if (temp_.empty()) return;  // a special file, written directly
    if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
      const std::string why = std::strerror(errno);
      discard();
      throw std::runtime_error("cannot write " + path_ + ": " + why);
    }
    detail::drop_temporary(slot_);
    slot_ = -1;
    temp_.clear();
  }

 private:
  void discard() {
    if (file_ != nullptr) std::fclose(file_);
    file_ = nullptr;
    if (!temp_.empty()) ::unlink(temp_.c_str());
    temp_.clear();
    detail::drop_temporary(slot_);
    slot_ = -1;
  }

  std::string path_, temp_;
  std::FILE* file_ = nullptr;
  int slot_ = -1;
};

/// A std::streambuf writing straight to a FILE* (an OutputFile's, or stdout), for code that
/// writes to a std::ostream.
class FileStreamBuf : public std::streambuf {
 public:
  explicit FileStreamBuf(std::FILE* f) : f_(f) {}

 protected:
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    return std::fputc(c, f_) == EOF ? traits_type::eof() : c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    return static_cast<std::streamsize>(std::fwrite(s, 1, static_cast<std::size_t>(n), f_));
  }
  int sync() override { return std::fflush(f_) == 0 ? 0 : -1; }

 private:
  std::FILE* f_;
};

/// Writes `text` to `path` through an OutputFile (all or nothing).
inline void write_file(const std::string& path, const std::string& text) {
  OutputFile f(path);
  if (std::fwrite(text.data(), 1, text.size(), f.get()) != text.size())
    throw std::runtime_error("write error on " + path);
  f.commit();
}

}  // namespace rcac_examples
