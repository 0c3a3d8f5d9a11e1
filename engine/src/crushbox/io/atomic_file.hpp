// Whole-file writes that are atomic and checked: the bytes go to `<path>.tmp-<pid>` beside
// the target, are synced, and the temporary is renamed onto `path`. Any failure (a full
// disk, a file-size limit, a rename onto a directory) throws std::runtime_error naming the
// path and the system's reason, and removes the temporary, so a reader sees either the old
// file or the complete new one. Used by the HDF5 layer (io/hdf5.hpp) and the text outputs.
#pragma once
#include <cstddef>
#include <string>

namespace crushbox {

class AtomicFile {
 public:
  // Creates the temporary now, so that an unwritable directory is found before any work.
  explicit AtomicFile(std::string path);
  AtomicFile(AtomicFile&& o) noexcept;
  AtomicFile& operator=(AtomicFile&&) = delete;
  AtomicFile(const AtomicFile&) = delete;
  ~AtomicFile();  // removes the temporary unless committed

  // Writes all of `data` to the temporary, syncs it and renames it onto the path.
  void commit(const void* data, std::size_t size);
  // Removes the temporary (idempotent, never throws).
  void discard() noexcept;
  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return tmp_; }

 private:
  [[noreturn]] void fail(const std::string& what, int err);
  std::string path_, tmp_;
  int fd_ = -1;
};

// `text` into `path` through an AtomicFile.
void write_text_atomic(const std::string& path, const std::string& text);

}  // namespace crushbox
