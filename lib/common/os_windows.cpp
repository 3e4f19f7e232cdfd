// os.h on Windows: Win32's wide-character (UTF-16) file API and the Microsoft CRT, compiled only
// on _WIN32. Written against the documented API and never built here (no Windows compiler in
// CI): README, "Portability", lists what is left before MSVC builds strata.
#include "common/os.h"

#ifdef _WIN32

#ifndef NOMINMAX
#define NOMINMAX
#endif
#ifndef WIN32_LEAN_AND_MEAN
#define WIN32_LEAN_AND_MEAN
#endif
#include <windows.h>

#include <io.h>
#include <stdio.h>

#include <csignal>

namespace strata::os {

namespace {

HANDLE handle_of(intptr_t h) { return reinterpret_cast<HANDLE>(h); }
intptr_t stored(HANDLE h) { return h == INVALID_HANDLE_VALUE ? -1 : reinterpret_cast<intptr_t>(h); }

// UTF-8 to UTF-16 into `out` (capacity wchar_ts, with the terminating zero); false when it does
// not fit or is not UTF-8. Allocates nothing, for remove_file in a signal handler.
bool widen_into(const char* utf8, wchar_t* out, int capacity) {
  return MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, utf8, -1, out, capacity) > 0;
}

std::wstring widen(const std::string& utf8) {
  const int n = MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, utf8.c_str(), -1, nullptr, 0);
  if (n <= 0) return std::wstring();  // not UTF-8: the empty name fails to open, with an error
  std::wstring wide(size_t(n), L'\0');
  MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, utf8.c_str(), -1, &wide[0], n);
  wide.resize(size_t(n) - 1);
  return wide;
}

// FILE_FLAG_BACKUP_SEMANTICS lets CreateFileW open a directory, so that it is examined and
// refused by kind like on POSIX instead of failing with "access denied".
HANDLE open_existing(const std::string& path, DWORD access, DWORD flags) {
  return CreateFileW(widen(path).c_str(), access, FILE_SHARE_READ | FILE_SHARE_WRITE | FILE_SHARE_DELETE, nullptr,
                     OPEN_EXISTING, FILE_FLAG_BACKUP_SEMANTICS | flags, nullptr);
}

bool status_of(HANDLE h, FileStatus* status) {
  BY_HANDLE_FILE_INFORMATION info;
  if (!GetFileInformationByHandle(h, &info)) return false;
  status->id = FileId{uint64_t(info.dwVolumeSerialNumber), uint64_t(info.nFileIndexHigh) << 32 | info.nFileIndexLow};
  status->size = uint64_t(info.nFileSizeHigh) << 32 | info.nFileSizeLow;
  if (info.dwFileAttributes & FILE_ATTRIBUTE_DIRECTORY)
    status->kind = FileKind::directory;
  else
    status->kind = GetFileType(h) == FILE_TYPE_DISK ? FileKind::regular : FileKind::other;  // not a pipe or console
  return true;
}

}  // namespace

std::string last_error_text() {
  const DWORD code = GetLastError();
  char text[512];
  DWORD n = FormatMessageA(FORMAT_MESSAGE_FROM_SYSTEM | FORMAT_MESSAGE_IGNORE_INSERTS, nullptr, code, 0, text,
                           DWORD(sizeof text), nullptr);
  while (n > 0 && (text[n - 1] == '\n' || text[n - 1] == '\r' || text[n - 1] == '.')) --n;
  return n > 0 ? std::string(text, n) : "Windows error " + std::to_string(code);
}

bool file_status(const std::string& path, FileStatus* status) {
  const HANDLE h = open_existing(path, FILE_READ_ATTRIBUTES, 0);
  if (h == INVALID_HANDLE_VALUE) return false;
  const bool ok = status_of(h, status);
  CloseHandle(h);
  return ok;
}

InputFile::~InputFile() {
  if (handle_ != -1) CloseHandle(handle_of(handle_));
}

bool InputFile::open(const std::string& path, bool no_follow) {
  // FILE_FLAG_OPEN_REPARSE_POINT opens a symlink itself, which is then refused.
  const HANDLE h = open_existing(path, GENERIC_READ, no_follow ? FILE_FLAG_OPEN_REPARSE_POINT : 0);
  if (h != INVALID_HANDLE_VALUE && no_follow) {
    BY_HANDLE_FILE_INFORMATION info;
    if (!GetFileInformationByHandle(h, &info) || (info.dwFileAttributes & FILE_ATTRIBUTE_REPARSE_POINT)) {
      CloseHandle(h);
      SetLastError(ERROR_CANT_ACCESS_FILE);
      return false;
    }
  }
  handle_ = stored(h);
  return handle_ != -1;
}

bool InputFile::status(FileStatus* status) const { return status_of(handle_of(handle_), status); }

int64_t InputFile::read(void* data, size_t size) {
  DWORD n = 0;
  const DWORD chunk = size > (DWORD(1) << 30) ? (DWORD(1) << 30) : DWORD(size);
  if (!ReadFile(handle_of(handle_), data, chunk, &n, nullptr)) return -1;
  return int64_t(n);
}

OutputFile::~OutputFile() { close(); }

OutputFile::Created OutputFile::create_new(const std::string& path) {
  // CREATE_NEW fails when the name exists (a file, a directory or a symlink): never another file.
  const HANDLE h =
      CreateFileW(widen(path).c_str(), GENERIC_WRITE, 0, nullptr, CREATE_NEW, FILE_ATTRIBUTE_NORMAL, nullptr);
  handle_ = stored(h);
  if (handle_ != -1) return Created::yes;
  const DWORD error = GetLastError();
  return error == ERROR_FILE_EXISTS || error == ERROR_ALREADY_EXISTS ? Created::name_exists
         : error == ERROR_PATH_NOT_FOUND                             ? Created::no_folder
                                                                     : Created::failed;
}

bool OutputFile::write_all(const void* data, size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    DWORD n = 0;
    const DWORD chunk = size > (DWORD(1) << 30) ? (DWORD(1) << 30) : DWORD(size);
    if (!WriteFile(handle_of(handle_), p, chunk, &n, nullptr) || n == 0) return false;
    p += n;
    size -= n;
  }
  return true;
}

bool OutputFile::close() {
  if (handle_ == -1) return true;
  const bool closed = CloseHandle(handle_of(handle_)) != 0;
  handle_ = -1;
  return closed;
}

bool replace_file(const std::string& from, const std::string& to) {
  // MoveFileExW replaces an existing target in one step on the same volume (the temporary is
  // always beside its target). ReplaceFileW would also keep the old file's attributes and ACL,
  // but fails when the target does not exist yet.
  return MoveFileExW(widen(from).c_str(), widen(to).c_str(), MOVEFILE_REPLACE_EXISTING | MOVEFILE_WRITE_THROUGH) != 0;
}

void remove_file(const char* path) noexcept {
  wchar_t wide[kMaxPathBytes];
  if (widen_into(path, wide, int(kMaxPathBytes))) DeleteFileW(wide);
}

SignalsBlocked::SignalsBlocked() {}
SignalsBlocked::~SignalsBlocked() {}

bool stderr_is_terminal() { return _isatty(_fileno(stderr)) != 0; }

void on_termination_signals(void (*handler)(int)) {
  for (int s : {SIGINT, SIGTERM, SIGBREAK}) std::signal(s, handler);
}

}  // namespace strata::os

#endif  // _WIN32
