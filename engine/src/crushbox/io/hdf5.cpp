#include "crushbox/io/hdf5.hpp"


#include <algorithm>
#include <cstdio>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <type_traits>

namespace crushbox::h5 {

namespace {

// The most specific message on HDF5's error stack (e.g. the errno text of a failed
// open), or "" if the stack is empty. Must be called before the next HDF5 call.
std::string library_message() {
  std::string msg;
  auto walk = [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
    auto* out = static_cast<std::string*>(data);
    if (out->empty() && e->desc) *out = e->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk, &msg);
  H5Eclear2(H5E_DEFAULT);
  return msg;
}

[[noreturn]] void throw_error(const std::string& file, const std::string& object,
                              const std::string& what) {
  const std::string lib = library_message();
  std::string m = file;
  if (!object.empty()) m += ": " + object;
  m += ": " + what;
  if (!lib.empty()) m += " (" + lib + ")";
  throw std::runtime_error(m);
}

// Property lists that keep the bytes deterministic: no object time stamps.
Handle group_create_plist() {
  Handle p(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  H5Pset_obj_track_times(p.get(), 0);
  return p;
}
Handle dataset_create_plist() {
  Handle p(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(p.get(), 0);
  return p;
}

Handle string_type(std::size_t len) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), len == 0 ? 1 : len);
  H5Tset_strpad(t.get(), H5T_STR_NULLPAD);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

std::vector<hsize_t> space_shape(hid_t space) {
  const int nd = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(nd > 0 ? nd : 0);
  if (nd > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

std::size_t element_count(const std::vector<hsize_t>& shape) {
  std::size_t n = 1;
  for (hsize_t d : shape) n *= d;
  return n;
}

// Reads a string-typed attribute or dataset (fixed or variable length, scalar or 1-D).
template <class ReadFn>
std::vector<std::string> read_string_values(hid_t ftype, std::size_t count, ReadFn&& read,
                                            const std::function<void(const std::string&)>& fail) {
  std::vector<std::string> out;
  if (H5Tget_class(ftype) != H5T_STRING) fail("is not a string");
  if (H5Tis_variable_str(ftype) > 0) {
    Handle mt(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mt.get(), H5T_VARIABLE);
    H5Tset_cset(mt.get(), H5Tget_cset(ftype));
    std::vector<char*> ptrs(count, nullptr);
    if (count > 0 && read(mt.get(), ptrs.data()) < 0) fail("cannot read strings");
    for (char* p : ptrs) {
      out.emplace_back(p ? p : "");
      if (p) H5free_memory(p);
    }
    return out;
  }
  const std::size_t len = H5Tget_size(ftype);
  std::vector<char> buf(len * count + 1, '\0');
  if (count > 0 && read(ftype, buf.data()) < 0) fail("cannot read strings");
  for (std::size_t k = 0; k < count; ++k) {
    const char* s = buf.data() + k * len;
    out.emplace_back(s, strnlen(s, len));
  }
  return out;
}

// The checksum HDF5 puts on its metadata (Jenkins lookup3). Exported by libhdf5 since
// 1.8.7 but declared only in its private headers.
extern "C" std::uint32_t H5_checksum_metadata(const void* data, std::size_t len, std::uint32_t initval);

// H5Fget_file_image clears the superblock's status flags (set while the file is open for
// writing) but, in HDF5 1.10, keeps the checksum computed with the flags set: the image
// then fails to open ("incorrect metadata checksum"). This recomputes it. The files are
// written with the 1.8 format bounds, hence a version 2 superblock with 8-byte addresses:
// signature (8), version, offset size, length size, flags (1 each), base address,
// extension address, end of file, root group header (8 each), checksum (4).
bool fix_superblock_checksum(std::vector<unsigned char>& image) {
  static const unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  constexpr std::size_t kChecked = 12 + 4 * 8;
  if (image.size() < kChecked + 4 || std::memcmp(image.data(), kSignature, 8) != 0 || image[8] != 2 ||
      image[9] != 8 || image[11] != 0)
    return false;
  const std::uint32_t sum = H5_checksum_metadata(image.data(), kChecked, 0);
  for (int b = 0; b < 4; ++b) image[kChecked + b] = static_cast<unsigned char>(sum >> (8 * b));  // little-endian
  return true;
}

}  // namespace

void silence_library_errors() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

// ------------------------------------------------------------------ Handle

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

void Handle::reset() {
  // The id may already be gone: File::commit closes every object of its file.
  if (id_ >= 0 && close_ && H5Iis_valid(id_) > 0) close_(id_);
  id_ = H5I_INVALID_HID;
}

// ------------------------------------------------------------------ Object

void Object::fail(const std::string& what, const std::string& child) const {
  throw_error(file_, child.empty() ? path_ : child_path(child), what);
}

std::string Object::child_path(const std::string& name) const {
  return path_ == "/" ? "/" + name : path_ + "/" + name;
}

void Object::set_attr(const std::string& name, const std::string& value) {
  if (H5Aexists(id(), name.c_str()) > 0) H5Adelete(id(), name.c_str());
  Handle type = string_type(value.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(id(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (a.get() < 0) fail("cannot create attribute '" + name + "'");
  // The buffer must hold the full fixed size (one NUL for an empty string).
  std::string buf = value;
  if (buf.empty()) buf.push_back('\0');
  if (H5Awrite(a.get(), type.get(), buf.data()) < 0) fail("cannot write attribute '" + name + "'");
}

void Object::set_attr(const std::string& name, double value) {
  if (H5Aexists(id(), name.c_str()) > 0) H5Adelete(id(), name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(id(), name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (a.get() < 0 || H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value) < 0)
    fail("cannot write attribute '" + name + "'");
}

void Object::set_attr(const std::string& name, std::int64_t value) {
  if (H5Aexists(id(), name.c_str()) > 0) H5Adelete(id(), name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(id(), name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (a.get() < 0 || H5Awrite(a.get(), H5T_NATIVE_INT64, &value) < 0)
    fail("cannot write attribute '" + name + "'");
}

bool Object::has_attr(const std::string& name) const { return H5Aexists(id(), name.c_str()) > 0; }

std::string Object::attr_string(const std::string& name) const {
  Handle a(H5Aopen(id(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (a.get() < 0) fail("no attribute '" + name + "'");
  Handle type(H5Aget_type(a.get()), H5Tclose);
  Handle space(H5Aget_space(a.get()), H5Sclose);
  const std::size_t n = element_count(space_shape(space.get()));
  auto values = read_string_values(
      type.get(), n, [&](hid_t mt, void* buf) { return H5Aread(a.get(), mt, buf); },
      [&](const std::string& w) { fail("attribute '" + name + "' " + w); });
  if (values.size() != 1) fail("attribute '" + name + "' is not a single string");
  return values[0];
}

double Object::attr_double(const std::string& name) const {
  Handle a(H5Aopen(id(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (a.get() < 0) fail("no attribute '" + name + "'");
  double v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v) < 0) fail("attribute '" + name + "' is not a number");
  return v;
}

std::int64_t Object::attr_int64(const std::string& name) const {
  Handle a(H5Aopen(id(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (a.get() < 0) fail("no attribute '" + name + "'");
  std::int64_t v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_INT64, &v) < 0) fail("attribute '" + name + "' is not an integer");
  return v;
}

std::vector<std::string> Object::attr_names() const {
  std::vector<std::string> names;
  auto cb = [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  hsize_t idx = 0;
  if (H5Aiterate2(id(), H5_INDEX_NAME, H5_ITER_INC, &idx, cb, &names) < 0) fail("cannot list attributes");
  return names;
}

// ------------------------------------------------------------------ Dataset

std::vector<hsize_t> Dataset::shape() const {
  Handle space(H5Dget_space(id()), H5Sclose);
  if (space.get() < 0) fail("cannot get dataspace");
  return space_shape(space.get());
}

hsize_t Dataset::rows_in(std::size_t n) const {
  const auto s = shape();
  std::size_t inner = 1;
  for (std::size_t k = 1; k < s.size(); ++k) inner *= s[k];
  if (inner == 0 || n % inner != 0) fail("appended data does not fill whole rows");
  return n / inner;
}

template <class T>
void Dataset::append(const T* data, hsize_t rows) {
  auto dims = shape();
  if (dims.empty()) fail("cannot append to a scalar dataset");
  if (rows == 0) return;
  const hsize_t old = dims[0];
  dims[0] += rows;
  if (H5Dset_extent(id(), dims.data()) < 0) fail("cannot extend (not an extensible dataset?)");
  Handle fspace(H5Dget_space(id()), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = old;
  count[0] = rows;
  H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  Handle mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
  if (H5Dwrite(id(), Type<T>::mem(), mspace.get(), fspace.get(), H5P_DEFAULT, data) < 0)
    fail("cannot append rows");
}

template <class T>
Array<T> Dataset::read() const {
  Array<T> out;
  Handle type(H5Dget_type(id()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) fail("is not numeric");
  // No silent conversion between integers and floating point (a float id, an integer radius).
  if (std::is_floating_point_v<T> != (cls == H5T_FLOAT))
    fail(std::is_floating_point_v<T> ? "is an integer dataset, expected floating point"
                                     : "is a floating-point dataset, expected integers");
  out.shape = shape();
  out.data.resize(element_count(out.shape));
  if (!out.data.empty() &&
      H5Dread(id(), Type<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data.data()) < 0)
    fail("cannot read");
  return out;
}

// ------------------------------------------------------------------ Group

Group Group::create_group(const std::string& name) {
  Handle gcpl = group_create_plist();
  Handle g(H5Gcreate2(id(), name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
  if (g.get() < 0) fail("cannot create group", name);
  return Group(std::move(g), file_, child_path(name));
}

Group Group::group(const std::string& name) const {
  if (!has(name)) fail("no such group", name);
  Handle g(H5Gopen2(id(), name.c_str(), H5P_DEFAULT), H5Gclose);
  if (g.get() < 0) fail("cannot open group", name);
  return Group(std::move(g), file_, child_path(name));
}

Dataset Group::dataset(const std::string& name) const {
  if (!has(name)) fail("no such dataset", name);
  Handle d(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (d.get() < 0) fail("cannot open dataset", name);
  return Dataset(std::move(d), file_, child_path(name));
}

bool Group::has(const std::string& name) const {
  // H5Lexists needs every intermediate link to exist, so check the path piecewise.
  std::size_t pos = 0;
  while (true) {
    const std::size_t slash = name.find('/', pos);
    const std::string prefix = name.substr(0, slash);
    if (prefix.empty() || H5Lexists(id(), prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (slash == std::string::npos) return true;
    pos = slash + 1;
  }
}

std::vector<std::string> Group::children() const {
  std::vector<std::string> names;
  auto cb = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  hsize_t idx = 0;
  if (H5Literate(id(), H5_INDEX_NAME, H5_ITER_INC, &idx, cb, &names) < 0) fail("cannot list members");
  return names;
}

template <class T>
Dataset Group::write(const std::string& name, const T* data, const std::vector<hsize_t>& shape) {
  Handle space(shape.empty() ? H5Screate(H5S_SCALAR)
                             : H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr),
               H5Sclose);
  if (space.get() < 0) fail("bad shape", name);
  Handle dcpl = dataset_create_plist();
  Handle d(H5Dcreate2(id(), name.c_str(), Type<T>::file(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
           H5Dclose);
  if (d.get() < 0) fail("cannot create dataset", name);
  if (element_count(shape) > 0 &&
      H5Dwrite(d.get(), Type<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail("cannot write dataset", name);
  return Dataset(std::move(d), file_, child_path(name));
}

Dataset Group::write_strings(const std::string& name, const std::vector<std::string>& values) {
  std::size_t len = 1;
  for (const auto& s : values) len = std::max(len, s.size());
  Handle type = string_type(len);
  std::vector<char> buf(len * values.size(), '\0');
  for (std::size_t k = 0; k < values.size(); ++k) std::memcpy(buf.data() + k * len, values[k].data(), values[k].size());
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle dcpl = dataset_create_plist();
  Handle d(H5Dcreate2(id(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
           H5Dclose);
  if (d.get() < 0) fail("cannot create dataset", name);
  if (n > 0 && H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
    fail("cannot write dataset", name);
  return Dataset(std::move(d), file_, child_path(name));
}

std::vector<std::string> Group::read_strings(const std::string& name) const {
  Dataset d = dataset(name);
  Handle type(H5Dget_type(d.id()), H5Tclose);
  const std::size_t n = element_count(d.shape());
  return read_string_values(
      type.get(), n, [&](hid_t mt, void* buf) { return H5Dread(d.id(), mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf); },
      [&](const std::string& w) { fail(w, name); });
}

template <class T>
Dataset Group::create_extensible(const std::string& name, const std::vector<hsize_t>& inner,
                                 hsize_t chunk_rows, int deflate) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{chunk_rows > 0 ? chunk_rows : 1};
  for (hsize_t d : inner) {
    dims.push_back(d);
    maxdims.push_back(d);
    chunk.push_back(d > 0 ? d : 1);
  }
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()), H5Sclose);
  Handle dcpl = dataset_create_plist();
  H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
  if (deflate > 0) H5Pset_deflate(dcpl.get(), static_cast<unsigned>(deflate));
  Handle d(H5Dcreate2(id(), name.c_str(), Type<T>::file(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
           H5Dclose);
  if (d.get() < 0) fail("cannot create extensible dataset", name);
  return Dataset(std::move(d), file_, child_path(name));
}

#define CRUSHBOX_H5_INSTANTIATE(T)                                                                   \
  template void Dataset::append<T>(const T*, hsize_t);                                               \
  template Array<T> Dataset::read<T>() const;                                                        \
  template Dataset Group::write<T>(const std::string&, const T*, const std::vector<hsize_t>&);       \
  template Dataset Group::create_extensible<T>(const std::string&, const std::vector<hsize_t>&, hsize_t, int);
CRUSHBOX_H5_INSTANTIATE(double)
CRUSHBOX_H5_INSTANTIATE(std::int64_t)
CRUSHBOX_H5_INSTANTIATE(std::int32_t)
CRUSHBOX_H5_INSTANTIATE(std::uint8_t)
#undef CRUSHBOX_H5_INSTANTIATE

// ------------------------------------------------------------------ File

File::File(std::string path, std::unique_ptr<AtomicFile> out, Handle h)
    : path_(std::move(path)), out_(std::move(out)), h_(std::move(h)) {
  Handle root(H5Gopen2(h_.get(), "/", H5P_DEFAULT), H5Gclose);
  if (root.get() < 0) throw_error(path_, "/", "cannot open the root group");
  root_.reset(new Group(std::move(root), path_, "/"));
}

File::File(File&& o) noexcept
    : path_(std::move(o.path_)), out_(std::move(o.out_)), h_(std::move(o.h_)), root_(std::move(o.root_)),
      done_(o.done_) {
  o.done_ = true;
}

const std::string& File::temp_path() const {
  static const std::string none;
  return out_ ? out_->temp_path() : none;
}

File File::create(const std::string& path) {
  silence_library_errors();
  auto out = std::make_unique<AtomicFile>(path);  // an unwritable directory fails here, before any work
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  H5Pset_obj_track_times(fcpl.get(), 0);  // the root group
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // In memory, grown 1 MiB at a time; the name only identifies the file inside HDF5.
  H5Pset_fapl_core(fapl.get(), std::size_t{1} << 20, 0);
  // 1.8 format: compact, and attributes larger than 64 KiB (the resolved scene) are allowed.
  H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18);
  // commit() must really close the file even if the caller still holds object handles.
  H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
  Handle f(H5Fcreate(out->temp_path().c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
  if (f.get() < 0) throw_error(path, "", "cannot create HDF5 file");
  return File(path, std::move(out), std::move(f));
}

File File::open(const std::string& path) {
  silence_library_errors();
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  if (f.get() < 0) throw_error(path, "", "cannot open HDF5 file");
  return File(path, nullptr, std::move(f));
}

void File::discard() noexcept {
  root_.reset();
  h_.reset();
  if (out_) out_->discard();
}

File::~File() {
  if (!done_) discard();
}

void File::commit() {
  if (done_ || !out_) throw std::runtime_error(path_ + ": commit() on a file not open for writing");
  done_ = true;
  root_.reset();
  const hid_t f = h_.get();
  // The flushed file is complete; its image is what goes to disk.
  std::vector<unsigned char> image;
  ssize_t size = H5Fflush(f, H5F_SCOPE_LOCAL) >= 0 ? H5Fget_file_image(f, nullptr, 0) : -1;
  if (size > 0) {
    image.resize(static_cast<std::size_t>(size));
    if (H5Fget_file_image(f, image.data(), image.size()) != size) size = -1;
  }
  const std::string lib = size < 0 ? library_message() : std::string();
  const bool closed = H5Fclose(f) >= 0;
  h_ = Handle();  // closed above
  if (size <= 0 || !closed || !fix_superblock_checksum(image)) {
    out_->discard();
    throw std::runtime_error(path_ + ": cannot build the HDF5 file image" + (lib.empty() ? "" : " (" + lib + ")"));
  }
  out_->commit(image.data(), image.size());  // throws naming the path and the cause
}

}  // namespace crushbox::h5
