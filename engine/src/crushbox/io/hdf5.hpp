// A small RAII layer over the HDF5 C API: File, Group, Dataset, attributes.
//
// Writing is atomic: File::create() builds the file in memory (HDF5's core driver, no
// backing store) and reserves `<path>.tmp-<pid>`; commit() writes the image there with
// checked writes and renames it to `<path>` (io/atomic_file.hpp). A File destroyed without
// commit() (an exception, an early return) removes the temporary, so a failed run leaves
// nothing behind. HDF5 itself never writes to disk: its sec2 driver lost an ENOSPC inside
// H5Dwrite (the file came out with a hole and no error), and a flush that failed on a full
// disk left the file half-closed, so that the library's cleanup at exit crashed
// (H5F__close_cb from H5_term_library, SIGSEGV).
//
// Output is byte-deterministic: object modification/creation times are not tracked, and
// nothing here writes a clock value unless the caller asks for one. The same sequence of
// calls gives the same file bytes.
//
// Every failure throws std::runtime_error naming the file and the object path.
// Not thread-safe (Debian's serial HDF5): use from one thread.
#pragma once
#include <hdf5.h>

#include "crushbox/io/atomic_file.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace crushbox::h5 {

// An n-dimensional array read back from a dataset, row-major.
template <class T>
struct Array {
  std::vector<hsize_t> shape;
  std::vector<T> data;
  std::size_t rows() const { return shape.empty() ? 1 : shape[0]; }
  std::size_t cols() const { return shape.size() < 2 ? 1 : shape[1]; }
  const T& operator()(std::size_t i, std::size_t j = 0) const { return data[i * cols() + j]; }
};

// Owns one hid_t and closes it with the matching H5*close. Move-only.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  void reset();

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// Element types the wrapper maps to fixed little-endian HDF5 types.
template <class T>
struct Type;
template <> struct Type<double> { static hid_t file() { return H5T_IEEE_F64LE; } static hid_t mem() { return H5T_NATIVE_DOUBLE; } };
template <> struct Type<std::int64_t> { static hid_t file() { return H5T_STD_I64LE; } static hid_t mem() { return H5T_NATIVE_INT64; } };
template <> struct Type<std::int32_t> { static hid_t file() { return H5T_STD_I32LE; } static hid_t mem() { return H5T_NATIVE_INT32; } };
template <> struct Type<std::uint8_t> { static hid_t file() { return H5T_STD_U8LE; } static hid_t mem() { return H5T_NATIVE_UINT8; } };

// Something that can carry attributes (a group or a dataset).
class Object {
 public:
  const std::string& path() const { return path_; }
  const std::string& file_name() const { return file_; }
  hid_t id() const { return h_.get(); }

  void set_attr(const std::string& name, const std::string& value);
  void set_attr(const std::string& name, const char* value) { set_attr(name, std::string(value)); }
  void set_attr(const std::string& name, double value);
  void set_attr(const std::string& name, std::int64_t value);
  void set_attr(const std::string& name, int value) { set_attr(name, std::int64_t{value}); }
  bool has_attr(const std::string& name) const;
  std::string attr_string(const std::string& name) const;  // fixed or variable length
  double attr_double(const std::string& name) const;
  std::int64_t attr_int64(const std::string& name) const;
  std::vector<std::string> attr_names() const;

 protected:
  Object(Handle h, std::string file, std::string path)
      : h_(std::move(h)), file_(std::move(file)), path_(std::move(path)) {}
  [[noreturn]] void fail(const std::string& what, const std::string& child = {}) const;
  std::string child_path(const std::string& name) const;

  Handle h_;
  std::string file_, path_;
};

// A dataset. Extensible datasets (created by Group::create_extensible) grow along
// their first axis with append().
class Dataset : public Object {
 public:
  std::vector<hsize_t> shape() const;
  // Appends rows (row-major, the trailing shape must match) to an extensible dataset.
  template <class T>
  void append(const T* data, hsize_t rows);
  template <class T>
  void append(const std::vector<T>& data) { append(data.data(), rows_in(data.size())); }
  template <class T>
  Array<T> read() const;

 private:
  friend class Group;
  using Object::Object;
  hsize_t rows_in(std::size_t n) const;
};

class Group : public Object {
 public:
  Group create_group(const std::string& name);
  Group group(const std::string& name) const;  // opens an existing group
  Dataset dataset(const std::string& name) const;
  bool has(const std::string& name) const;
  // Names of the direct children, in name order.
  std::vector<std::string> children() const;

  // Fixed-size dataset of `shape` (row-major data; shape {} = scalar).
  template <class T>
  Dataset write(const std::string& name, const T* data, const std::vector<hsize_t>& shape);
  template <class T>
  Dataset write(const std::string& name, const std::vector<T>& data) {
    return write(name, data.data(), {static_cast<hsize_t>(data.size())});
  }
  // N×cols dataset from a flat row-major vector of N·cols values.
  template <class T>
  Dataset write_rows(const std::string& name, const std::vector<T>& flat, hsize_t cols) {
    return write(name, flat.data(), {static_cast<hsize_t>(cols ? flat.size() / cols : 0), cols});
  }
  // 1-D dataset of fixed-length, null-padded UTF-8 strings.
  Dataset write_strings(const std::string& name, const std::vector<std::string>& values);
  // Empty dataset of shape {0, inner...}, unlimited along the first axis, in chunks of
  // chunk_rows rows, optionally deflate-compressed (level 1..9; 0 = none).
  template <class T>
  Dataset create_extensible(const std::string& name, const std::vector<hsize_t>& inner,
                            hsize_t chunk_rows, int deflate = 0);

  template <class T>
  Array<T> read(const std::string& name) const { return dataset(name).read<T>(); }
  std::vector<std::string> read_strings(const std::string& name) const;

 private:
  friend class File;
  using Object::Object;
};

class File {
 public:
  // New file written atomically (see the header comment). Overwrites `path` on commit().
  static File create(const std::string& path);
  // Existing file, read-only.
  static File open(const std::string& path);

  File(File&&) noexcept;
  File& operator=(File&&) = delete;
  File(const File&) = delete;
  // Closes the file (invalidating its groups and datasets); an uncommitted new file's
  // temporary is removed.
  ~File();

  Group& root() { return *root_; }
  const Group& root() const { return *root_; }
  // Closes the file, writes its image to the temporary and renames that onto the final
  // path. Handles to groups and datasets of this file become invalid. Throws on failure,
  // naming the path and the cause (e.g. "No space left on device"), and removes the temporary.
  void commit();
  const std::string& path() const { return path_; }
  const std::string& temp_path() const;

 private:
  File(std::string path, std::unique_ptr<AtomicFile> out, Handle h);
  void discard() noexcept;

  std::string path_;
  std::unique_ptr<AtomicFile> out_;  // null for a file opened for reading
  Handle h_;
  std::unique_ptr<Group> root_;  // a pointer so that File can be moved
  bool done_ = false;
};

// Turns off HDF5's own error printing (this layer reports through exceptions). Called
// by File::create/open; idempotent.
void silence_library_errors();

}  // namespace crushbox::h5
