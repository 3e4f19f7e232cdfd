// The operating system calls strata makes, behind one interface: POSIX in os_posix.cpp, Win32 and
// the Microsoft CRT in os_windows.cpp (compiled only on _WIN32; written against the documented
// API, never built here). files.cpp builds strata's file rules on these; the CLI asks for the
// terminal and the signals here. Paths are UTF-8 (UTF-16 for Win32's W functions).
//
// A call that fails returns false (or -1); last_error_text(), called right after it, says why.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#ifndef _WIN32
#include <signal.h>
#endif

#include "common/files.h"

namespace strata::os {

// The longest path (bytes, with the terminating zero) a signal handler can remove: the handler
// works on preallocated names of this size.
constexpr size_t kMaxPathBytes = 4096;

enum class FileKind { regular, directory, other };  // other: a FIFO, device or socket

struct FileStatus {
  FileId id;  // POSIX: device and inode; Windows: volume serial number and file index
  FileKind kind = FileKind::other;
  uint64_t size = 0;
};

// The message of the last failed call (strerror(errno); Windows: FormatMessage(GetLastError())).
std::string last_error_text();

// The file `path` names, symlinks followed.
bool file_status(const std::string& path, FileStatus* status);

// A file opened for reading, closed when destroyed. Opening never blocks (a FIFO without a
// writer does not hang) and never makes the file a controlling terminal.
class InputFile {
 public:
  InputFile() = default;
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  // `no_follow`: a symlink as the last component fails.
  bool open(const std::string& path, bool no_follow);
  bool status(FileStatus* status) const;
  // Up to `size` bytes into `data`: the count read, 0 at the end of the file, -1 on an error.
  int64_t read(void* data, size_t size);

 private:
  intptr_t handle_ = -1;  // a file descriptor, or a Win32 HANDLE
};

// A new file of this process, closed when destroyed.
class OutputFile {
 public:
  enum class Created { yes, name_exists, no_folder, failed };

  OutputFile() = default;
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Creates `path` exclusively: never an existing file, nor a symlink's target.
  Created create_new(const std::string& path);
  bool write_all(const void* data, size_t size);
  // Closes the file; false when the written bytes may not have reached it.
  bool close();

 private:
  intptr_t handle_ = -1;
};

// Renames `from` over `to` (replacing `to` when it exists) in one step.
bool replace_file(const std::string& from, const std::string& to);

// Removes a file, ignoring failure. Allocates nothing: callable from a signal handler.
void remove_file(const char* path) noexcept;

// Every signal is blocked on this thread while it lives (POSIX). Windows has no signal masks (its
// console runs a SIGINT handler on a thread of its own), so there it does nothing.
class SignalsBlocked {
 public:
  SignalsBlocked();
  ~SignalsBlocked();
  SignalsBlocked(const SignalsBlocked&) = delete;
  SignalsBlocked& operator=(const SignalsBlocked&) = delete;

 private:
#ifndef _WIN32
  sigset_t previous_;  // the thread's mask before
#endif
};

// Whether standard error is a terminal.
bool stderr_is_terminal();

// Calls `handler` on the signals that end a process politely: SIGINT, SIGTERM and SIGHUP
// (Windows: SIGINT, SIGTERM and SIGBREAK, Ctrl-Break).
void on_termination_signals(void (*handler)(int));

}  // namespace strata::os
