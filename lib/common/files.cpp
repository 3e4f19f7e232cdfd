// Reading regular files, identity of files, and output written through temporaries.
#include "common/files.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <random>

#include "common/error.h"

namespace strata {
namespace fs = std::filesystem;

namespace {

FileId id_of(const struct stat& st) { return FileId{uint64_t(st.st_dev), uint64_t(st.st_ino)}; }

std::string errno_text() { return std::strerror(errno); }

// The temporaries alive in this process, for the signal handler: fixed slots (no allocation, no
// lock; the handler only reads a slot's state and unlinks its name). A slot is claimed (1) while
// its name is copied in, live (2) while the temporary exists, free (0) otherwise. A temporary
// created when every slot is taken, or with a name longer than a slot, is still removed on every
// error path, just not on a signal.
constexpr size_t kSlots = 64;
struct Slot {
  std::atomic<int> state{0};
  char path[PATH_MAX];
};
Slot g_slots[kSlots];
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

int register_temporary(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (size_t i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!g_slots[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(2);
    return int(i);
  }
  return -1;
}

void unregister_temporary(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0);
}

// Six random letters or digits: what mkstemp puts in its XXXXXX.
std::string random_suffix() {
  static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  std::random_device device;
  uint64_t bits = uint64_t(device()) << 32 | device();
  std::string suffix;
  for (int i = 0; i < 6; ++i, bits /= 62) suffix += kAlphabet[bits % 62];
  return suffix;
}

bool write_all(int fd, const void* data, size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= size_t(n);
  }
  return true;
}

}  // namespace

std::optional<FileId> file_id(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return id_of(st);
}

SourceFile source_file(const std::string& path) {
  struct stat st;
  require(::stat(path.c_str(), &st) == 0, path + ": cannot examine: " + errno_text());
  return SourceFile{path, id_of(st), uint64_t(st.st_size)};
}

std::vector<uint8_t> read_regular_file(const std::string& path, const std::string& what, SourceFile* source,
                                       bool no_follow) {
  // "what: path: problem", or "path: problem" when what is the path itself.
  const std::string prefix = what == path ? path + ": " : what + ": " + path + ": ";
  const int flags = O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY | (no_follow ? O_NOFOLLOW : 0);
  const int fd = ::open(path.c_str(), flags);
  require(fd >= 0, prefix + "cannot open: " + errno_text());
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st;
  require(::fstat(fd, &st) == 0, prefix + "cannot examine: " + errno_text());
  require(!S_ISDIR(st.st_mode), prefix + "is a directory");
  require(S_ISREG(st.st_mode), prefix + "is not a regular file (a FIFO, device or socket)");
  // The size is that of a regular file; a file that shrinks while read is cut where it ends.
  std::vector<uint8_t> data(size_t(st.st_size));
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::read(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    require(n >= 0, prefix + "cannot read: " + errno_text());
    if (n == 0) break;
    done += size_t(n);
  }
  data.resize(done);
  if (source) *source = SourceFile{path, id_of(st), uint64_t(done)};
  return data;
}

void require_not_source(const std::string& output, const std::vector<SourceFile>& sources) {
  const std::optional<FileId> id = file_id(output);
  if (!id) return;
  for (const SourceFile& source : sources)
    require(!(source.id == *id), output + ": is the same file as " + source.path +
                                     ", which this command reads; refusing to overwrite it (choose another output)");
}

OutputFiles::OutputFiles(std::vector<SourceFile> sources) : sources_(std::move(sources)) {}

OutputFiles::~OutputFiles() {
  for (Pending& p : pending_) discard(p);
}

void OutputFiles::discard(Pending& pending) {
  if (pending.temporary.empty()) return;
  ::unlink(pending.temporary.c_str());
  unregister_temporary(pending.registry_slot);
  pending.temporary.clear();
}

void OutputFiles::write(const std::string& target, std::initializer_list<ByteSpan> parts) {
  require_not_source(target, sources_);
  std::error_code ec;
  require(!fs::is_directory(target, ec), target + ": is a directory");
  const std::string canonical = fs::weakly_canonical(target, ec).string();
  if (!ec) {
    for (const std::string& earlier : canonical_targets_)
      require(earlier != canonical, target + ": two files of this output have this name");
    canonical_targets_.push_back(canonical);
  }

  const fs::path target_path(target);
  const fs::path folder = target_path.parent_path().empty() ? fs::path(".") : target_path.parent_path();
  // The file is created and its name registered with every signal blocked on this thread, so a
  // handler (the CLI writes on one thread) never runs between the two and misses a live file.
  sigset_t all, previous;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, &previous);
  std::string temporary;
  int fd = -1;
  for (int attempt = 0; fd < 0 && attempt < 100; ++attempt) {
    temporary = (folder / ("." + target_path.filename().string() + ".strata-tmp-" + random_suffix())).string();
    // O_EXCL: a new file of our own, never an existing one or a symlink's target.
    fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  const int open_error = errno;
  const int slot = fd >= 0 ? register_temporary(temporary) : -1;
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  if (fd < 0) {
    require(open_error != ENOENT, target + ": cannot create it: the folder " + folder.string() + " does not exist");
    throw Error(target + ": cannot create a file in " + folder.string() + ": " + std::strerror(open_error));
  }
  pending_.push_back(Pending{target, temporary, slot, 0});
  std::string failure;
  for (const ByteSpan& part : parts) {
    if (!write_all(fd, part.data, part.size)) {
      failure = errno_text();
      break;
    }
    pending_.back().bytes += part.size;
  }
  if (::close(fd) != 0 && failure.empty()) failure = errno_text();
  require(failure.empty(), target + ": cannot write: " + failure);
}

std::vector<WrittenFile> OutputFiles::commit() {
  std::vector<WrittenFile> written;
  for (Pending& p : pending_) {
    require(::rename(p.temporary.c_str(), p.target.c_str()) == 0, p.target + ": cannot replace: " + errno_text());
    unregister_temporary(p.registry_slot);
    p.temporary.clear();
    written.push_back(WrittenFile{p.target, p.bytes});
  }
  pending_.clear();
  return written;
}

void remove_live_temporaries() noexcept {
  for (Slot& slot : g_slots)
    if (slot.state.load() == 2) ::unlink(slot.path);
}

}  // namespace strata
