#include "ripples/io/h5.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>

namespace ripples::h5 {
namespace {

// HDF5 registers an atexit handler that closes every file still open. A file whose close failed
// (a full disk) stays half-open, and that handler then crashes in H5F__close_cb (HDF5 1.10.8):
// the process would die with SIGSEGV after reporting the error. Every file here is closed by its
// owner (RAII), so the handler is not needed; H5dont_atexit must run before any other HDF5 call,
// hence at static initialisation.
const bool kNoAtexitHandler = [] {
  H5dont_atexit();
  return true;
}();

// HDF5 prints its error stack to stderr by default; we report through IoError instead.
void silence_hdf5() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

// The description of the innermost error on HDF5's stack (where it was detected), then clears it.
std::string take_hdf5_message() {
  std::string message;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
        if (n == 0 && e->desc) *static_cast<std::string*>(out) = e->desc;
        return 0;
      },
      &message);
  H5Eclear2(H5E_DEFAULT);
  std::replace(message.begin(), message.end(), '\n', ' ');  // some embed a ctime() date
  return message;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  const std::string detail = take_hdf5_message();
  throw IoError(detail.empty() ? fmt::format("'{}': {}", path, what)
                               : fmt::format("'{}': {}: {}", path, what, detail));
}

// HDF5 converts strings only between types of the same character set.
Id string_type(const File& f, std::size_t size, H5T_cset_t cset = H5T_CSET_UTF8) {
  Id t(f.check(H5Tcopy(H5T_C_S1), "cannot create a string type"), H5Tclose);
  f.check(H5Tset_size(t, size), "cannot create a string type");
  f.check(H5Tset_cset(t, cset), "cannot create a string type");
  return t;
}

Id scalar_space(const File& f) {
  return Id(f.check(H5Screate(H5S_SCALAR), "cannot create a dataspace"), H5Sclose);
}

template <class T>
void write_attr_of(const File& f, hid_t obj, const char* name, hid_t type, const T* value) {
  const std::string what = fmt::format("cannot write attribute {}", name);
  Id a(f.check(H5Acreate2(obj, name, type, scalar_space(f), H5P_DEFAULT, H5P_DEFAULT), what),
       H5Aclose);
  f.check(H5Awrite(a, type, value), what);
}

// Opens a scalar attribute of obj and checks its type class is one of `a` or `b`.
struct OpenAttr {
  Id attr, type;
};
OpenAttr open_attr(const File& f, hid_t obj, const char* name, H5T_class_t a, H5T_class_t b) {
  const std::string what = fmt::format("cannot read attribute {}", name);
  if (f.check(H5Aexists(obj, name), what) == 0) f.fail(fmt::format("missing attribute {}", name));
  Id attr(f.check(H5Aopen(obj, name, H5P_DEFAULT), what), H5Aclose);
  Id type(f.check(H5Aget_type(attr), what), H5Tclose);
  Id space(f.check(H5Aget_space(attr), what), H5Sclose);
  const H5T_class_t c = H5Tget_class(type);
  if ((c != a && c != b) || f.check(H5Sget_simple_extent_npoints(space), what) != 1)
    f.fail(fmt::format("attribute {} has the wrong type or shape", name));
  return {std::move(attr), std::move(type)};
}

}  // namespace

File File::create(const std::string& path, hsize_t userblock) {
  silence_hdf5();
  Id fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  if (fcpl < 0 || (userblock > 0 && H5Pset_userblock(fcpl, userblock) < 0))
    h5::fail(path, "cannot create HDF5 file");
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
  if (id < 0) h5::fail(path, "cannot create HDF5 file");
  return File(id, path);
}

File File::open_image(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  silence_hdf5();
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // The core driver, no backing store: HDF5 reads the image and never touches the disk.
  if (fapl < 0 || H5Pset_fapl_core(fapl, 1 << 16, false) < 0 ||
      H5Pset_file_image(fapl, const_cast<std::uint8_t*>(bytes.data()), bytes.size()) < 0)
    h5::fail(path, "cannot open HDF5 file");
  // The core driver refuses an image whose name exists on disk; this one cannot (path is a
  // regular file, not a folder), and the counter keeps two open images apart.
  static std::atomic<std::uint64_t> counter{0};
  const std::string name = fmt::format("{}/ripples-image-{}", path, ++counter);
  const hid_t id = H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl);
  if (id < 0) h5::fail(path, "cannot open HDF5 file");
  return File(id, path);
}

namespace {
// An existing HDF5 file opened with flags; `failure` names what could not be done.
hid_t open_existing(const std::string& path, unsigned flags, const char* failure) {
  silence_hdf5();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) h5::fail(path, "no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) h5::fail(path, "not an HDF5 file");
  const hid_t id = H5Fopen(path.c_str(), flags, H5P_DEFAULT);
  if (id < 0) h5::fail(path, failure);
  return id;
}
}  // namespace

File File::open_write(const std::string& path) {
  return File(open_existing(path, H5F_ACC_RDWR, "cannot open HDF5 file for writing"), path);
}

File File::open_read(const std::string& path) {
  return File(open_existing(path, H5F_ACC_RDONLY, "cannot open HDF5 file"), path);
}

void File::fail(const std::string& what) const {
  h5::fail(path_, what);
}

void File::flush() const {
  check(H5Fflush(id_, H5F_SCOPE_LOCAL), "cannot flush");
}

void File::sync() const {
  flush();
  void* handle = nullptr;
  check(H5Fget_vfd_handle(id_, H5P_DEFAULT, &handle), "cannot get the file descriptor");
  if (!handle || ::fsync(*static_cast<int*>(handle)) != 0)
    fail(fmt::format("cannot fsync: {}", std::strerror(errno)));
}

void File::hold_metadata_until_flush() const {
  const std::string what = "cannot configure the metadata cache";
  H5AC_cache_config_t c;
  c.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  check(H5Fget_mdc_config(id_, &c), what);
  c.evictions_enabled = false;
  c.incr_mode = H5C_incr__off;
  c.flash_incr_mode = H5C_flash_incr__off;
  c.decr_mode = H5C_decr__off;
  check(H5Fset_mdc_config(id_, &c), what);
}

void File::close() {
  check(id_.reset(), "cannot close");
}

Id create_group(const File& f, const std::string& name, bool track_order) {
  const std::string what = "cannot create group " + name;
  Id gcpl(f.check(H5Pcreate(H5P_GROUP_CREATE), what), H5Pclose);
  if (track_order)
    f.check(H5Pset_link_creation_order(gcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), what);
  return Id(f.check(H5Gcreate2(f, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT), what), H5Gclose);
}

void write_attr(const File& f, hid_t obj, const char* name, double value) {
  write_attr_of(f, obj, name, H5T_NATIVE_DOUBLE, &value);
}

void write_attr(const File& f, hid_t obj, const char* name, std::uint64_t value) {
  write_attr_of(f, obj, name, H5T_NATIVE_UINT64, &value);
}

void write_attr(const File& f, hid_t obj, const char* name, const std::string& value) {
  const char* p = value.c_str();
  write_attr_of(f, obj, name, string_type(f, H5T_VARIABLE), &p);
}

void write_string(const File& f, const std::string& name, const std::string& value) {
  const std::string what = "cannot write " + name;
  const Id type = string_type(f, H5T_VARIABLE);
  Id d(f.check(H5Dcreate2(f, name.c_str(), type, scalar_space(f), H5P_DEFAULT, H5P_DEFAULT,
                          H5P_DEFAULT),
               what),
       H5Dclose);
  const char* p = value.c_str();
  f.check(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p), what);
}

Id create_dataset(const File& f, const std::string& name, hid_t type, std::vector<hsize_t> dims,
                  hsize_t chunk_rows) {
  const std::string what = "cannot create dataset " + name;
  std::vector<hsize_t> max = dims;
  Id dcpl(f.check(H5Pcreate(H5P_DATASET_CREATE), what), H5Pclose);
  if (chunk_rows > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = chunk_rows;
    max[0] = H5S_UNLIMITED;
    for (std::size_t i = 1; i < dims.size(); ++i) {
      if (dims[i] == 0) max[i] = H5S_UNLIMITED;  // a chunk cannot be empty, nor exceed max
      chunk[i] = std::max<hsize_t>(dims[i], 1);
    }
    f.check(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), what);
  }
  Id space(f.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max.data()), what),
           H5Sclose);
  return Id(f.check(H5Dcreate2(f, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), what),
            H5Dclose);
}

template <class T>
void write_dataset(const File& f, const std::string& name, std::vector<hsize_t> dims,
                   const T* data) {
  Id d = create_dataset(f, name, native_type<T>(), std::move(dims));
  // An empty std::vector may have no storage; HDF5 refuses a null buffer even for 0 elements.
  if (data)
    f.check(H5Dwrite(d, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
            "cannot write " + name);
}

template <class T>
void append_row(const File& f, hid_t dset, const std::string& name, const T* row) {
  const std::string what = "cannot append to " + name;
  Id space(f.check(H5Dget_space(dset), what), H5Sclose);
  const int rank = f.check(H5Sget_simple_extent_ndims(space), what);
  std::vector<hsize_t> dims(rank), start(rank, 0);
  f.check(H5Sget_simple_extent_dims(space, dims.data(), nullptr), what);
  std::vector<hsize_t> count = dims;
  start[0] = dims[0];
  count[0] = 1;
  dims[0] += 1;
  f.check(H5Dset_extent(dset, dims.data()), what);
  Id file_space(f.check(H5Dget_space(dset), what), H5Sclose);
  f.check(
      H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
      what);
  Id mem_space(f.check(H5Screate_simple(rank, count.data(), nullptr), what), H5Sclose);
  f.check(H5Dwrite(dset, native_type<T>(), mem_space, file_space, H5P_DEFAULT, row), what);
}

bool exists(const File& f, const std::string& name) {
  // H5Lexists fails, rather than answering no, when an intermediate group is missing.
  for (std::size_t end = name.find('/', 1);; end = name.find('/', end + 1)) {
    const std::string prefix = name.substr(0, end);
    if (f.check(H5Lexists(f, prefix.c_str(), H5P_DEFAULT), "cannot look up " + prefix) == 0)
      return false;
    if (end == std::string::npos) return true;
  }
}

std::string read_string_attr(const File& f, const char* name) { return read_string_attr(f, f, name); }
double read_double_attr(const File& f, const char* name) { return read_double_attr(f, f, name); }
std::int64_t read_int_attr(const File& f, const char* name) { return read_int_attr(f, f, name); }

std::string read_string_attr(const File& f, hid_t obj, const char* name) {
  const std::string what = fmt::format("cannot read attribute {}", name);
  const OpenAttr a = open_attr(f, obj, name, H5T_STRING, H5T_STRING);
  const H5T_cset_t cset = H5Tget_cset(a.type);
  if (f.check(H5Tis_variable_str(a.type), what) > 0) {
    char* p = nullptr;
    f.check(H5Aread(a.attr, string_type(f, H5T_VARIABLE, cset), &p), what);
    const std::unique_ptr<char, herr_t (*)(void*)> owned(p, H5free_memory);
    return p ? std::string(p) : std::string();
  }
  const std::size_t size = H5Tget_size(a.type);
  std::string s(size + 1, '\0');  // room for the terminator HDF5 writes
  f.check(H5Aread(a.attr, string_type(f, size + 1, cset), s.data()), what);
  s.resize(s.find('\0'));
  return s;
}

double read_double_attr(const File& f, hid_t obj, const char* name) {
  double v = 0;
  const OpenAttr a = open_attr(f, obj, name, H5T_FLOAT, H5T_INTEGER);
  f.check(H5Aread(a.attr, H5T_NATIVE_DOUBLE, &v), fmt::format("cannot read attribute {}", name));
  return v;
}

std::int64_t read_int_attr(const File& f, hid_t obj, const char* name) {
  std::int64_t v = 0;
  const OpenAttr a = open_attr(f, obj, name, H5T_INTEGER, H5T_INTEGER);
  f.check(H5Aread(a.attr, H5T_NATIVE_INT64, &v), fmt::format("cannot read attribute {}", name));
  return v;
}

std::uint64_t read_uint_attr(const File& f, hid_t obj, const char* name) {
  std::uint64_t v = 0;
  const OpenAttr a = open_attr(f, obj, name, H5T_INTEGER, H5T_INTEGER);
  if (H5Tget_sign(a.type) == H5T_SGN_2) {
    std::int64_t s = 0;
    f.check(H5Aread(a.attr, H5T_NATIVE_INT64, &s), fmt::format("cannot read attribute {}", name));
    if (s < 0) f.fail(fmt::format("attribute {} = {} is negative", name, s));
    return static_cast<std::uint64_t>(s);
  }
  f.check(H5Aread(a.attr, H5T_NATIVE_UINT64, &v), fmt::format("cannot read attribute {}", name));
  return v;
}

bool attr_exists(const File& f, hid_t obj, const char* name) {
  return f.check(H5Aexists(obj, name), fmt::format("cannot look up attribute {}", name)) > 0;
}

void delete_attr(const File& f, hid_t obj, const char* name) {
  f.check(H5Adelete(obj, name), fmt::format("cannot delete attribute {}", name));
}

std::vector<std::string> attr_names(const File& f, hid_t obj) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  f.check(H5Aiterate2(
              obj, H5_INDEX_NAME, H5_ITER_INC, &idx,
              [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
                static_cast<std::vector<std::string>*>(out)->emplace_back(name);
                return 0;
              },
              &names),
          "cannot list attributes");
  return names;
}

Id open_group(const File& f, const std::string& name) {
  if (!exists(f, name)) f.fail("missing group " + name);
  return Id(f.check(H5Gopen2(f, name.c_str(), H5P_DEFAULT), "cannot open group " + name), H5Gclose);
}

Id open_dataset(const File& f, const std::string& name) {
  if (!exists(f, name)) f.fail("missing dataset " + name);
  return Id(f.check(H5Dopen2(f, name.c_str(), H5P_DEFAULT), "cannot open dataset " + name), H5Dclose);
}

std::vector<hsize_t> extent(const File& f, hid_t dset, const std::string& name) {
  const std::string what = "cannot read the shape of " + name;
  Id space(f.check(H5Dget_space(dset), what), H5Sclose);
  const int rank = f.check(H5Sget_simple_extent_ndims(space), what);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) f.check(H5Sget_simple_extent_dims(space, dims.data(), nullptr), what);
  return dims;
}

void set_rows(const File& f, hid_t dset, const std::string& name, hsize_t rows) {
  std::vector<hsize_t> dims = extent(f, dset, name);
  if (dims.empty()) f.fail(name + " is a scalar, not an extendible dataset");
  dims[0] = rows;
  f.check(H5Dset_extent(dset, dims.data()), "cannot resize " + name);
}

void remove(const File& f, const std::string& name) {
  f.check(H5Ldelete(f, name.c_str(), H5P_DEFAULT), "cannot delete " + name);
}

std::vector<std::string> list_objects(const File& f) {
  std::vector<std::string> names;
  f.check(H5Lvisit(
              f, H5_INDEX_NAME, H5_ITER_INC,
              [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
                static_cast<std::vector<std::string>*>(out)->push_back(std::string("/") + name);
                return 0;
              },
              &names),
          "cannot list the objects");
  return names;
}

std::string read_string(const File& f, const std::string& name) {
  const std::string what = "cannot read " + name;
  Id d = open_dataset(f, name);
  Id type(f.check(H5Dget_type(d), what), H5Tclose);
  Id space(f.check(H5Dget_space(d), what), H5Sclose);
  if (H5Tget_class(type) != H5T_STRING || f.check(H5Tis_variable_str(type), what) <= 0 ||
      f.check(H5Sget_simple_extent_npoints(space), what) != 1)
    f.fail(name + " is not a scalar variable-length string");
  char* p = nullptr;
  f.check(H5Dread(d, string_type(f, H5T_VARIABLE, H5Tget_cset(type)), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p), what);
  const std::unique_ptr<char, herr_t (*)(void*)> owned(p, H5free_memory);
  return p ? std::string(p) : std::string();
}

template <class T>
std::vector<T> read_vector(const File& f, const std::string& name) {
  const std::string what = "cannot read " + name;
  if (!exists(f, name)) f.fail("missing dataset " + name);
  Id d(f.check(H5Dopen2(f, name.c_str(), H5P_DEFAULT), what), H5Dclose);
  Id type(f.check(H5Dget_type(d), what), H5Tclose);
  Id space(f.check(H5Dget_space(d), what), H5Sclose);
  const H5T_class_t expected = std::is_floating_point_v<T> ? H5T_FLOAT : H5T_INTEGER;
  if (H5Tget_class(type) != expected || f.check(H5Sget_simple_extent_ndims(space), what) != 1)
    f.fail(fmt::format("{} is not a 1-D {} dataset", name,
                       expected == H5T_FLOAT ? "floating-point" : "integer"));
  hsize_t n = 0;
  f.check(H5Sget_simple_extent_dims(space, &n, nullptr), what);
  // A corrupt or hostile file may claim any length: refuse one its stored data cannot hold (we
  // never compress, so a dataset's storage holds all its values) before allocating for it.
  const hsize_t stored = H5Dget_storage_size(d);
  if (n > 0 && n > stored / sizeof(T))
    f.fail(fmt::format("{} claims {} values but stores {} bytes: the file is corrupt", name, n, stored));
  std::vector<T> v(n);
  if (n > 0) f.check(H5Dread(d, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), what);
  return v;
}

std::vector<std::vector<double>> read_rows(const File& f, const std::string& name, hsize_t first, hsize_t count) {
  const std::string what = "cannot read " + name;
  if (!exists(f, name)) f.fail("missing dataset " + name);
  Id d(f.check(H5Dopen2(f, name.c_str(), H5P_DEFAULT), what), H5Dclose);
  Id type(f.check(H5Dget_type(d), what), H5Tclose);
  Id space(f.check(H5Dget_space(d), what), H5Sclose);
  if (H5Tget_class(type) != H5T_FLOAT || f.check(H5Sget_simple_extent_ndims(space), what) != 2)
    f.fail(fmt::format("{} is not a 2-D floating-point dataset", name));
  hsize_t dims[2] = {0, 0};
  f.check(H5Sget_simple_extent_dims(space, dims, nullptr), what);
  if (first + count > dims[0] || count == 0)
    f.fail(fmt::format("{} has {} rows: cannot read rows {} to {}", name, dims[0], first, first + count - 1));
  // As read_vector: refuse rows the dataset's storage cannot hold before allocating for them.
  const hsize_t stored = H5Dget_storage_size(d);
  if (dims[1] > stored / sizeof(double) / count)
    f.fail(fmt::format("{} claims rows of {} values that its {} bytes cannot hold: the file is corrupt", name,
                       dims[1], stored));
  const hsize_t start[2] = {first, 0}, block[2] = {count, dims[1]};
  f.check(H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, block, nullptr), what);
  Id mem(f.check(H5Screate_simple(2, block, nullptr), what), H5Sclose);
  std::vector<double> flat(count * dims[1]);
  f.check(H5Dread(d, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, flat.data()), what);
  std::vector<std::vector<double>> rows(count);
  for (hsize_t r = 0; r < count; ++r)
    rows[r].assign(flat.begin() + static_cast<std::ptrdiff_t>(r * dims[1]),
                   flat.begin() + static_cast<std::ptrdiff_t>((r + 1) * dims[1]));
  return rows;
}

#define RIPPLES_H5_INSTANTIATE(T)                                                                  \
  template void write_dataset<T>(const File&, const std::string&, std::vector<hsize_t>, const T*); \
  template void append_row<T>(const File&, hid_t, const std::string&, const T*);                   \
  template std::vector<T> read_vector<T>(const File&, const std::string&);
RIPPLES_H5_INSTANTIATE(double)
RIPPLES_H5_INSTANTIATE(float)  // the RIPPLES_SINGLE_PRECISION build
RIPPLES_H5_INSTANTIATE(std::uint64_t)
RIPPLES_H5_INSTANTIATE(std::uint8_t)
#undef RIPPLES_H5_INSTANTIATE

}  // namespace ripples::h5
