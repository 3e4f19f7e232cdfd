// Files as strata reads and writes them: inputs are read only when they are regular files, and
// outputs never replace an input.
//
// Reading opens without blocking and checks what was opened (a FIFO, directory or device is an
// Error, never a hang or a huge allocation). Writing goes through OutputFiles: every output file
// is written to a new temporary beside it (a random name, created exclusively, so a planted
// symlink or a second strata process cannot share it) and the temporaries are renamed over the
// outputs only when all of them are complete. Files are compared by identity (device and inode),
// so "./in.glb", an absolute path, a symlink or a hard link to an input are all recognised.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

namespace strata {

// What makes a file itself: two paths name one file exactly when their ids are equal.
struct FileId {
  uint64_t device = 0;
  uint64_t inode = 0;
  bool operator==(const FileId& other) const { return device == other.device && inode == other.inode; }
};

// A file a command reads (an input, or a file an input references): outputs must not replace it.
struct SourceFile {
  std::string path;  // as it was opened
  FileId id;
  uint64_t bytes = 0;
};

// A file an output step wrote (after its rename): the bytes are the ones this process wrote.
struct WrittenFile {
  std::string path;
  uint64_t bytes = 0;
};

// The sum of .bytes over SourceFiles or WrittenFiles.
template <class Files>
uint64_t total_bytes(const std::vector<Files>& files) {
  uint64_t total = 0;
  for (const Files& f : files) total += f.bytes;
  return total;
}

// The id of the file `path` names, symlinks followed; nullopt when there is none.
std::optional<FileId> file_id(const std::string& path);

// The existing file `path` names as a SourceFile (for inputs not read through read_regular_file).
// Throws Error when it cannot be examined.
SourceFile source_file(const std::string& path);

// Reads a whole file, which must be a regular file. It is opened non-blocking (a FIFO never
// hangs) and examined once open: "PATH: is a directory" or "PATH: is not a regular file (a FIFO,
// device or socket)" otherwise. `what` starts every message. `source` (if given) receives what
// was read. `no_follow` refuses a symlink as the last component (for paths already resolved).
std::vector<uint8_t> read_regular_file(const std::string& path, const std::string& what, SourceFile* source = nullptr,
                                       bool no_follow = false);

// Throws Error, naming both paths, when `output` is one of `sources` (by identity).
void require_not_source(const std::string& output, const std::vector<SourceFile>& sources);

// Bytes to write, without copying them.
struct ByteSpan {
  const void* data;
  size_t size;
  ByteSpan(const std::vector<uint8_t>& bytes) : data(bytes.data()), size(bytes.size()) {}
  ByteSpan(const std::string& text) : data(text.data()), size(text.size()) {}
};

// One output step of several files: write() puts each file's bytes into a temporary
// ".NAME.strata-tmp-XXXXXX" in the target's folder; commit() renames them over their targets in
// the order written. Until commit() no target is touched; the destructor removes every temporary
// not renamed (an Error, an exception, an early return). Not copyable.
class OutputFiles {
 public:
  // `sources`: the files this step must never replace (checked by identity in write()).
  explicit OutputFiles(std::vector<SourceFile> sources = {});
  ~OutputFiles();
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;

  // Refuses (Error naming both paths) a target that is a source, a target already written in
  // this step, or a directory; a missing folder is an Error naming the target.
  void write(const std::string& target, std::initializer_list<ByteSpan> parts);
  // Renames every temporary over its target; returns the files written.
  std::vector<WrittenFile> commit();

 private:
  struct Pending {
    std::string target;
    std::string temporary;
    int registry_slot;
    uint64_t bytes;
  };
  void discard(Pending& pending);
  std::vector<SourceFile> sources_;
  std::vector<std::string> canonical_targets_;
  std::vector<Pending> pending_;
};

// Removes every temporary an OutputFiles holds at this moment. Async-signal-safe (only unlink on
// preallocated names): a SIGINT/SIGTERM handler calls it before re-raising the signal. kill -9
// cannot be caught: it may leave a ".NAME.strata-tmp-XXXXXX" file beside the output.
void remove_live_temporaries() noexcept;

}  // namespace strata
