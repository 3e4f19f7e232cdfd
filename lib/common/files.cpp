// Reading regular files, identity of files, and output written through temporaries, over the
// operating system's calls in os.h (POSIX or Win32).
#include "common/files.h"

#include <atomic>
#include <cstring>
#include <filesystem>
#include <random>

#include "common/error.h"
#include "common/os.h"

namespace strata {
namespace fs = std::filesystem;

namespace {

// The temporaries alive in this process, for the signal handler: fixed slots (no allocation, no
// lock; the handler only reads a slot's state and unlinks its name). A slot is claimed (1) while
// its name is copied in, live (2) while the temporary exists, free (0) otherwise. A temporary
// created when every slot is taken, or with a name longer than a slot, is still removed on every
// error path, just not on a signal.
constexpr size_t kSlots = 64;
struct Slot {
  std::atomic<int> state{0};
  char path[os::kMaxPathBytes];
};
Slot g_slots[kSlots];
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

int register_temporary(const std::string& path) {
  if (path.size() >= os::kMaxPathBytes) return -1;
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

}  // namespace

std::optional<FileId> file_id(const std::string& path) {
  os::FileStatus status;
  if (!os::file_status(path, &status)) return std::nullopt;
  return status.id;
}

SourceFile source_file(const std::string& path) {
  os::FileStatus status;
  const bool examined = os::file_status(path, &status);  // before the message reads its error
  require(examined, path + ": cannot examine: " + os::last_error_text());
  return SourceFile{path, status.id, status.size};
}

std::vector<uint8_t> read_regular_file(const std::string& path, const std::string& what, SourceFile* source,
                                       bool no_follow, uint64_t max_bytes) {
  // "what: path: problem", or "path: problem" when what is the path itself.
  const std::string prefix = what == path ? path + ": " : what + ": " + path + ": ";
  os::InputFile file;
  // Each call made before the message that reads its error (arguments are evaluated in any order).
  const bool opened = file.open(path, no_follow);
  require(opened, prefix + "cannot open: " + os::last_error_text());
  os::FileStatus status;
  const bool examined = file.status(&status);
  require(examined, prefix + "cannot examine: " + os::last_error_text());
  require(status.kind != os::FileKind::directory, prefix + "is a directory");
  require(status.kind == os::FileKind::regular, prefix + "is not a regular file (a FIFO, device or socket)");
  require(status.size <= max_bytes, prefix + std::to_string(status.size) +
                                        " bytes is more than the memory cap leaves (" + std::to_string(max_bytes) +
                                        " bytes; a larger cap: --max-memory / max_memory)");
  require(status.size <= SIZE_MAX, prefix + std::to_string(status.size) + " bytes does not fit in memory");
  // The size is that of a regular file; a file that shrinks while read is cut where it ends.
  std::vector<uint8_t> data(size_t(status.size));
  size_t done = 0;
  while (done < data.size()) {
    const int64_t n = file.read(data.data() + done, data.size() - done);
    require(n >= 0, prefix + "cannot read: " + os::last_error_text());
    if (n == 0) break;
    done += size_t(n);
  }
  data.resize(done);
  if (source) *source = SourceFile{path, status.id, uint64_t(done)};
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
  os::remove_file(pending.temporary.c_str());
  unregister_temporary(pending.registry_slot);
  pending.temporary.clear();
}

void OutputFiles::write(const std::string& target, std::initializer_list<ByteSpan> parts) {
  require_not_source(target, sources_);
  std::error_code ec;
  require(!fs::is_directory(fs::u8path(target), ec), target + ": is a directory");
  const std::string canonical = fs::weakly_canonical(fs::u8path(target), ec).u8string();
  if (!ec) {
    for (const std::string& earlier : canonical_targets_)
      require(earlier != canonical, target + ": two files of this output have this name");
    canonical_targets_.push_back(canonical);
  }

  // Paths are UTF-8 (u8path, u8string: on Windows the narrow forms would be the ANSI code page).
  const fs::path target_path = fs::u8path(target);
  const fs::path folder = target_path.parent_path().empty() ? fs::path(".") : target_path.parent_path();
  std::string temporary;
  os::OutputFile file;
  os::OutputFile::Created created = os::OutputFile::Created::failed;
  std::string create_error;
  int slot = -1;
  {
    // The file is created and its name registered with every signal blocked on this thread, so a
    // handler (the CLI writes on one thread) never runs between the two and misses a live file.
    const os::SignalsBlocked blocked;
    for (int attempt = 0; attempt < 100; ++attempt) {
      const std::string name = "." + target_path.filename().u8string() + ".strata-tmp-" + random_suffix();
      temporary = (folder / fs::u8path(name)).u8string();
      created = file.create_new(temporary);
      if (created != os::OutputFile::Created::name_exists) break;
    }
    if (created == os::OutputFile::Created::yes)
      slot = register_temporary(temporary);
    else
      create_error = os::last_error_text();
  }
  if (created != os::OutputFile::Created::yes) {
    require(created != os::OutputFile::Created::no_folder,
            target + ": cannot create it: the folder " + folder.u8string() + " does not exist");
    throw Error(target + ": cannot create a file in " + folder.u8string() + ": " + create_error);
  }
  pending_.push_back(Pending{target, temporary, slot, 0});
  std::string failure;
  for (const ByteSpan& part : parts) {
    if (!file.write_all(part.data, part.size)) {
      failure = os::last_error_text();
      break;
    }
    pending_.back().bytes += part.size;
  }
  if (!file.close() && failure.empty()) failure = os::last_error_text();
  require(failure.empty(), target + ": cannot write: " + failure);
}

std::vector<WrittenFile> OutputFiles::commit() {
  std::vector<WrittenFile> written;
  for (Pending& p : pending_) {
    const bool replaced = os::replace_file(p.temporary, p.target);
    require(replaced, p.target + ": cannot replace: " + os::last_error_text());
    unregister_temporary(p.registry_slot);
    p.temporary.clear();
    written.push_back(WrittenFile{p.target, p.bytes});
  }
  pending_.clear();
  return written;
}

void remove_live_temporaries() noexcept {
  for (Slot& slot : g_slots)
    if (slot.state.load() == 2) os::remove_file(slot.path);
}

}  // namespace strata
