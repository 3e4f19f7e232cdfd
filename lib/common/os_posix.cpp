// os.h on POSIX systems (Linux, macOS, the BSDs; also WebAssembly's emulated POSIX).
#include "common/os.h"

#ifndef _WIN32

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace strata::os {

namespace {

FileStatus status_of(const struct stat& st) {
  FileStatus s;
  s.id = FileId{uint64_t(st.st_dev), uint64_t(st.st_ino)};
  s.kind = S_ISREG(st.st_mode) ? FileKind::regular : S_ISDIR(st.st_mode) ? FileKind::directory : FileKind::other;
  s.size = uint64_t(st.st_size);
  return s;
}

}  // namespace

std::string last_error_text() { return std::strerror(errno); }

bool file_status(const std::string& path, FileStatus* status) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return false;
  *status = status_of(st);
  return true;
}

InputFile::~InputFile() {
  if (handle_ >= 0) ::close(int(handle_));
}

bool InputFile::open(const std::string& path, bool no_follow) {
  const int flags = O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY | (no_follow ? O_NOFOLLOW : 0);
  handle_ = ::open(path.c_str(), flags);
  return handle_ >= 0;
}

bool InputFile::status(FileStatus* status) const {
  struct stat st;
  if (::fstat(int(handle_), &st) != 0) return false;
  *status = status_of(st);
  return true;
}

int64_t InputFile::read(void* data, size_t size) {
  for (;;) {
    const ssize_t n = ::read(int(handle_), data, size);
    if (n >= 0 || errno != EINTR) return int64_t(n);
  }
}

OutputFile::~OutputFile() { close(); }

OutputFile::Created OutputFile::create_new(const std::string& path) {
  // O_EXCL: a new file of our own, never an existing one or a symlink's target.
  handle_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (handle_ >= 0) return Created::yes;
  return errno == EEXIST ? Created::name_exists : errno == ENOENT ? Created::no_folder : Created::failed;
}

bool OutputFile::write_all(const void* data, size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(int(handle_), p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= size_t(n);
  }
  return true;
}

bool OutputFile::close() {
  if (handle_ < 0) return true;
  const bool closed = ::close(int(handle_)) == 0;
  handle_ = -1;
  return closed;
}

bool replace_file(const std::string& from, const std::string& to) { return ::rename(from.c_str(), to.c_str()) == 0; }

void remove_file(const char* path) noexcept { ::unlink(path); }

SignalsBlocked::SignalsBlocked() {
  sigset_t all;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, &previous_);
}

SignalsBlocked::~SignalsBlocked() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

void on_termination_signals(void (*handler)(int)) {
  struct sigaction action {};
  action.sa_handler = handler;
  sigemptyset(&action.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &action, nullptr);
}

}  // namespace strata::os

#endif  // !_WIN32
