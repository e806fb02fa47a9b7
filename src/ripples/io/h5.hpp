// Thin RAII layer over the HDF5 C API, private to ripples_io.
//
// Every failure becomes an IoError "'<file>': <operation>: <HDF5's innermost message>"; HDF5's own
// printing of its error stack is switched off when a file is opened or created. Object names are
// absolute paths in the file ("/snapshots/000001/position") and appear as such in the messages.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "ripples/io/run_output.hpp"

namespace ripples::h5 {

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Id {
 public:
  using Closer = herr_t (*)(hid_t);
  Id() = default;
  Id(hid_t id, Closer close) noexcept : id_(id), close_(close) {}
  Id(Id&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      close_ = o.close_;
    }
    return *this;
  }
  ~Id() { reset(); }
  operator hid_t() const { return id_; }  // NOLINT(google-explicit-constructor): for the C API
  // Closes now; returns the close status (negative on failure).
  herr_t reset() noexcept {
    herr_t r = 0;
    if (id_ >= 0 && close_) r = close_(id_);
    id_ = H5I_INVALID_HID;
    return r;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// An open file and its name, for the messages.
class File {
 public:
  // Truncates. With userblock > 0 (a power of two, at least 512), HDF5 leaves that many bytes at
  // the start of the file for the caller (sealed_file.hpp).
  static File create(const std::string& path, hsize_t userblock = 0);
  static File open_read(const std::string& path);  // read-only; refuses a missing or non-HDF5 file
  // Read-only, from the bytes of a file already read (and checked) in memory; path is for the
  // messages only and is not opened again.
  static File open_image(const std::string& path, const std::vector<std::uint8_t>& bytes);
  static File open_write(const std::string& path);  // read-write; refuses a missing or non-HDF5 file
  const std::string& path() const { return path_; }
  operator hid_t() const { return id_; }  // NOLINT(google-explicit-constructor)

  // Throws IoError "'<path>': <what>", followed by HDF5's message if it has one.
  [[noreturn]] void fail(const std::string& what) const;
  template <class T>
  T check(T result, const std::string& what) const {
    static_assert(std::is_signed_v<T>);
    if (result < 0) fail(what);
    return result;
  }
  void flush() const;
  // H5Fflush, then fsync of the file: on disk even if the machine stops (sec2 driver only).
  void sync() const;
  // The metadata cache writes nothing to the file between two flushes (no evictions), so that a
  // process killed between flushes leaves the file as it was at the last one, plus raw data in
  // space that the metadata on disk does not reference. The cache then holds all the metadata
  // touched since the file was opened (kilobytes per dataset).
  void hold_metadata_until_flush() const;
  void close();  // closes now and reports a failure, which the destructor cannot

 private:
  File(hid_t id, std::string path) : id_(id, H5Fclose), path_(std::move(path)) {}
  Id id_;
  std::string path_;
};

// Memory type and HDF5 type class of the element types we store.
template <class T>
hid_t native_type() {
  static_assert(std::is_same_v<T, double> || std::is_same_v<T, float> || std::is_same_v<T, std::uint64_t> ||
                std::is_same_v<T, std::uint8_t>);
  if constexpr (std::is_same_v<T, double>) return H5T_NATIVE_DOUBLE;
  if constexpr (std::is_same_v<T, float>) return H5T_NATIVE_FLOAT;  // RIPPLES_SINGLE_PRECISION
  if constexpr (std::is_same_v<T, std::uint64_t>) return H5T_NATIVE_UINT64;
  if constexpr (std::is_same_v<T, std::uint8_t>) return H5T_NATIVE_UINT8;
}

// ---- Writing.
// With track_order, readers (h5py, H5Literate by H5_INDEX_CRT_ORDER) list members in the order
// they were created rather than by name.
Id create_group(const File& f, const std::string& name, bool track_order = false);
void write_attr(const File& f, hid_t obj, const char* name, double value);
void write_attr(const File& f, hid_t obj, const char* name, std::uint64_t value);
void write_attr(const File& f, hid_t obj, const char* name, const std::string& value);
// A scalar variable-length UTF-8 string dataset.
void write_string(const File& f, const std::string& name, const std::string& value);

// Creates a dataset of extent dims stored as type. With chunk_rows > 0 the first dimension is
// unlimited and chunked by that many rows (the other dimensions whole).
Id create_dataset(const File& f, const std::string& name, hid_t type, std::vector<hsize_t> dims,
                  hsize_t chunk_rows = 0);
// Creates a fixed-size dataset and writes all of it from data (dims elements of T).
template <class T>
void write_dataset(const File& f, const std::string& name, std::vector<hsize_t> dims,
                   const T* data);
template <class T>
void write_vector(const File& f, const std::string& name, std::span<const T> v) {
  write_dataset(f, name, {v.size()}, v.data());
}
// Grows the first dimension of dset by one and writes row there (one row's worth of T).
template <class T>
void append_row(const File& f, hid_t dset, const std::string& name, const T* row);

// ---- Reading; each throws IoError naming the file and the object on any problem.
bool exists(const File& f, const std::string& name);  // checks every component of the path
// Scalar attributes of the root group; numbers are converted from any integer or float type.
std::string read_string_attr(const File& f, const char* name);
double read_double_attr(const File& f, const char* name);
std::int64_t read_int_attr(const File& f, const char* name);
// The same on any object (a group or dataset opened with open_group / open_dataset).
std::string read_string_attr(const File& f, hid_t obj, const char* name);
double read_double_attr(const File& f, hid_t obj, const char* name);
std::int64_t read_int_attr(const File& f, hid_t obj, const char* name);
std::uint64_t read_uint_attr(const File& f, hid_t obj, const char* name);  // refuses a negative one
bool attr_exists(const File& f, hid_t obj, const char* name);
void delete_attr(const File& f, hid_t obj, const char* name);
std::vector<std::string> attr_names(const File& f, hid_t obj);
Id open_group(const File& f, const std::string& name);
Id open_dataset(const File& f, const std::string& name);
// A scalar variable-length string dataset (write_string).
std::string read_string(const File& f, const std::string& name);
// The current dimensions of dset (named name, for the messages).
std::vector<hsize_t> extent(const File& f, hid_t dset, const std::string& name);
// Sets the first dimension of an extendible dataset (cuts rows off, or adds fill rows).
void set_rows(const File& f, hid_t dset, const std::string& name, hsize_t rows);
// Unlinks an object (a group with everything in it).
void remove(const File& f, const std::string& name);
// The absolute paths of every object in the file, parents before children.
std::vector<std::string> list_objects(const File& f);
// A 1-D dataset of the class of T (integer or float), converted to T.
template <class T>
std::vector<T> read_vector(const File& f, const std::string& name);
// Rows first .. first + count - 1 of a 2-D floating-point dataset (a space-time diagram), each as
// a vector; a range past the last row is refused.
std::vector<std::vector<double>> read_rows(const File& f, const std::string& name, hsize_t first, hsize_t count);

}  // namespace ripples::h5
