// Structure-aware fuzzing behind the seal (docs/reliability.md, "Fuzzing behind the seal"): the
// fuzzer's bytes are decoded as a few edits of a valid ripples HDF5 file, made with the HDF5 C API,
// so that the file stays valid HDF5 and only its content is wrong. The targets then seal the file
// again (a bed or a checkpoint) and run the real readers on it.
//
// An input is: a selector byte (the target's base file and options; FuzzedDataProvider takes
// numbers from the end of the input, strings from its start), then up to kMaxEdits edits,
// each an operation, an object or attribute index (into the file's objects listed by name, parents
// first) and the operation's arguments. The operations:
//   datasets    delete; set values (one, all, the first, the last, every other) to NaN, +-Inf, 0,
//               -0, -1, huge, tiny, 2^32, 2^63, UINT64_MAX, another element's value (duplicate ids),
//               a scaled or shifted value; swap or reverse elements; resize (shorter, longer, empty,
//               one, 2^40 values claimed with nothing stored); another type (float <-> integer,
//               uint8, float32, a string); another rank (scalar, (n,1), (1,n), (n/2,2), flattened);
//               a group instead; a copy of another dataset instead
//   strings     (a scalar string dataset: /config) truncated, a line deleted or doubled, bytes
//               from the input inserted, replaced by them
//   groups      delete (with everything in it); a dataset instead; a copy of another group instead
//   attributes  delete; another value (the tables above, +-1, x2, /2, 1 + 1e-15); another type
//               (string, double, negative int64, uint64, a 2-element array, a fixed-length string);
//               a string changed, emptied or replaced; one attribute added to another object
// An edit HDF5 refuses is skipped. HDF5 is only written through its API, so what reaches our
// readers is valid HDF5 with wrong content, never HDF5's own corrupt-file crashes (sealed_file.hpp).
#pragma once

#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "ripples/io/sealed_file.hpp"

namespace ripples::fuzz {

inline constexpr int kMaxEdits = 4;
// Datasets and attributes larger than this are not read back for an edit (the huge ones made by a
// resize: they store nothing).
inline constexpr hsize_t kMaxEditElements = hsize_t(1) << 20;

namespace detail {

struct Object {
  std::string path;
  H5O_type_t type;
};
struct Attribute {
  std::string object, name;
};

inline herr_t visit(hid_t, const char* name, const H5O_info_t* info, void* data) {
  auto* out = static_cast<std::vector<Object>*>(data);
  out->push_back({std::strcmp(name, ".") == 0 ? std::string("/") : "/" + std::string(name), info->type});
  return 0;
}

// Owns an HDF5 id (any kind: H5Idec_ref closes each).
struct Hid {
  hid_t id = H5I_INVALID_HID;
  explicit Hid(hid_t i) : id(i) {}
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() {
    if (id >= 0) H5Idec_ref(id);
  }
  bool ok() const { return id >= 0; }
  operator hid_t() const { return id; }  // NOLINT(google-explicit-constructor)
};

// A value for an edit: one of the table, one relative to the old value (+1, -1, x2, /2; for a
// double also x(1 + 1e-15), -x and x1e10), or any (the input's next bytes).
template <class T, std::size_t N>
T pick(FuzzedDataProvider& in, T old, const T (&table)[N]) {
  constexpr bool floating = std::is_floating_point_v<T>;
  const std::size_t k = in.ConsumeIntegralInRange<std::size_t>(0, N + (floating ? 7 : 4));
  if (k < N) return table[k];
  switch (k - N) {
    case 0: return old + 1;
    case 1: return old - 1;
    case 2: return old * 2;
    case 3: return old / 2;
    default: break;
  }
  if constexpr (floating) {
    if (k - N == 4) return old * (1 + 1e-15);
    if (k - N == 5) return -old;
    if (k - N == 6) return old * 1e10;
    return in.ConsumeFloatingPoint<T>();
  } else {
    return in.ConsumeIntegral<T>();
  }
}

inline double pick_double(FuzzedDataProvider& in, double old) {
  static const double table[] = {std::numeric_limits<double>::quiet_NaN(),
                                 std::numeric_limits<double>::infinity(),
                                 -std::numeric_limits<double>::infinity(),
                                 0.0, -0.0, -1.0, 1.0, 0.5, 1e-300, 4.9e-324, 1e300, -1e300,
                                 std::numeric_limits<double>::max(), 1e20, 9007199254740993.0,
                                 18446744073709551616.0, 9223372036854775808.0, -9223372036854775808.0,
                                 1e6, 1e-9, 4294967296.0, -1e-9};
  return pick(in, old, table);
}

inline std::uint64_t pick_uint(FuzzedDataProvider& in, std::uint64_t old) {
  static const std::uint64_t table[] = {0, 1, 2, 3, 255, 256, 0x7fffffffULL, 0x80000000ULL, 0xffffffffULL,
                                        0x100000000ULL, (1ULL << 53) + 1, 0x7fffffffffffffffULL,
                                        0x8000000000000000ULL, ~0ULL, ~0ULL - 1, 1ULL << 40};
  return pick(in, old, table);
}

// x rounded down to an unsigned integer, 0 where it has none.
inline std::uint64_t to_uint(double x) { return x >= 0 && x < 1.8e19 ? static_cast<std::uint64_t>(x) : 0; }

inline hid_t new_string_type(std::size_t size) {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, size);
  H5Tset_cset(t, H5T_CSET_UTF8);
  return t;
}
inline Hid string_type(std::size_t size) { return Hid(new_string_type(size)); }

class Editor {
 public:
  Editor(hid_t file, FuzzedDataProvider& in) : f_(file), in_(in) {}

  void edit() {
    list();
    const int op = in_.ConsumeIntegralInRange<int>(0, 17);
    const auto pick = in_.ConsumeIntegral<std::uint16_t>();
    // RIPPLES_FUZZ_VERBOSE: which edit, on what (to tell what a saved input does).
    static const bool verbose = std::getenv("RIPPLES_FUZZ_VERBOSE") != nullptr;
    if (op < 10) {
      if (datasets_.empty()) return;
      const std::string& d = datasets_[pick % datasets_.size()];
      if (verbose) std::fprintf(stderr, "edit: dataset operation %d on %s\n", op, d.c_str());
      dataset_edit(op, d);
    } else if (op < 13) {
      if (groups_.size() < 2) return;  // not the root
      const std::string& g = groups_[1 + pick % (groups_.size() - 1)];
      if (verbose) std::fprintf(stderr, "edit: group operation %d on %s\n", op - 10, g.c_str());
      group_edit(op - 10, g);
    } else {
      if (attrs_.empty()) return;
      const Attribute& a = attrs_[pick % attrs_.size()];
      if (verbose) std::fprintf(stderr, "edit: attribute operation %d on %s %s\n", op - 13, a.object.c_str(), a.name.c_str());
      attribute_edit(op - 13, a);
    }
  }

 private:
  void list() {
    std::vector<Object> all;
    H5Ovisit2(f_, H5_INDEX_NAME, H5_ITER_INC, visit, &all, H5O_INFO_BASIC | H5O_INFO_NUM_ATTRS);
    datasets_.clear();
    groups_.clear();
    attrs_.clear();
    for (const Object& o : all) {
      if (o.type == H5O_TYPE_DATASET) datasets_.push_back(o.path);
      if (o.type == H5O_TYPE_GROUP) groups_.push_back(o.path);
      H5O_info_t info;
      if (H5Oget_info_by_name2(f_, o.path.c_str(), &info, H5O_INFO_NUM_ATTRS, H5P_DEFAULT) < 0) continue;
      for (hsize_t k = 0; k < info.num_attrs; ++k) {
        char name[256] = {};
        if (H5Aget_name_by_idx(f_, o.path.c_str(), H5_INDEX_NAME, H5_ITER_INC, k, name, sizeof name,
                               H5P_DEFAULT) > 0)
          attrs_.push_back({o.path, name});
      }
    }
  }

  // ---- Datasets.
  struct Values {
    H5T_class_t cls = H5T_NO_CLASS;
    Hid file_type{H5I_INVALID_HID};
    std::vector<hsize_t> dims;
    std::vector<double> reals;         // H5T_FLOAT
    std::vector<std::uint64_t> ints;   // H5T_INTEGER
    std::string text;                  // a scalar H5T_STRING
    bool chunked = false;
    hsize_t chunk0 = 0;
    std::size_t count() const {
      std::size_t n = 1;
      for (hsize_t d : dims) n *= static_cast<std::size_t>(d);
      return n;
    }
  };

  bool read(const std::string& path, Values& v) {
    Hid d(H5Dopen2(f_, path.c_str(), H5P_DEFAULT));
    if (!d.ok()) return false;
    v.file_type.id = H5Dget_type(d);
    Hid space(H5Dget_space(d));
    Hid dcpl(H5Dget_create_plist(d));
    if (!v.file_type.ok() || !space.ok() || !dcpl.ok()) return false;
    v.cls = H5Tget_class(v.file_type);
    const int rank = H5Sget_simple_extent_ndims(space);
    if (rank < 0 || rank > 4) return false;
    v.dims.resize(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space, v.dims.data(), nullptr);
    if (H5Pget_layout(dcpl) == H5D_CHUNKED) {
      std::vector<hsize_t> chunk(std::max(rank, 1));
      H5Pget_chunk(dcpl, rank, chunk.data());
      v.chunked = true;
      v.chunk0 = chunk[0];
    }
    for (hsize_t dim : v.dims)
      if (dim > kMaxEditElements) return false;
    const std::size_t n = v.count();
    if (n > kMaxEditElements) return false;
    if (v.cls == H5T_FLOAT) {
      v.reals.resize(n);
      return n == 0 || H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.reals.data()) >= 0;
    }
    if (v.cls == H5T_INTEGER) {
      v.ints.resize(n);
      return n == 0 || H5Dread(d, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.ints.data()) >= 0;
    }
    if (v.cls == H5T_STRING && rank == 0 && H5Tis_variable_str(v.file_type) > 0) {
      char* p = nullptr;
      const Hid mem = string_type(H5T_VARIABLE);
      if (H5Dread(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p) < 0) return false;
      v.text = p ? p : "";
      H5free_memory(p);
      return true;
    }
    return false;
  }

  // Writes v over path: in place if its type and extent are those of the dataset there, else as a
  // new dataset (chunked and extendible in its first dimension if the old one was).
  void write(const std::string& path, const Values& v, bool huge = false) {
    Hid old(H5Dopen2(f_, path.c_str(), H5P_DEFAULT));
    if (!old.ok()) return;
    Hid old_space(H5Dget_space(old));
    Hid old_type(H5Dget_type(old));
    std::vector<hsize_t> old_dims(std::max(0, H5Sget_simple_extent_ndims(old_space)));
    H5Sget_simple_extent_dims(old_space, old_dims.data(), nullptr);
    const bool same = !huge && old_dims == v.dims && H5Tequal(old_type, v.file_type) > 0;
    if (!same) {
      H5Idec_ref(old.id);
      old.id = H5I_INVALID_HID;
      if (H5Ldelete(f_, path.c_str(), H5P_DEFAULT) < 0) return;
    }
    const int rank = static_cast<int>(v.dims.size());
    Hid dset(H5I_INVALID_HID);
    if (same) {
      dset.id = old.id;
      old.id = H5I_INVALID_HID;
    } else {
      std::vector<hsize_t> dims = v.dims, maxdims = v.dims;
      if (huge && rank > 0) dims[0] = hsize_t(1) << 40;
      Hid dcpl(H5Pcreate(H5P_DATASET_CREATE));
      if ((v.chunked || huge) && rank > 0) {
        std::vector<hsize_t> chunk = dims;
        chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(v.chunk0 ? v.chunk0 : 1024, 1024));
        for (int k = 1; k < rank; ++k) chunk[k] = std::max<hsize_t>(1, std::min<hsize_t>(dims[k], 4096));
        maxdims[0] = H5S_UNLIMITED;
        H5Pset_chunk(dcpl, rank, chunk.data());
      }
      Hid space(rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims.data(), maxdims.data()));
      dset.id = H5Dcreate2(f_, path.c_str(), v.file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
      if (!dset.ok() || huge) return;  // a huge one stores nothing
    }
    if (v.cls == H5T_FLOAT && !v.reals.empty())
      H5Dwrite(dset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.reals.data());
    if (v.cls == H5T_INTEGER && !v.ints.empty())
      H5Dwrite(dset, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.ints.data());
    if (v.cls == H5T_STRING) {
      const char* p = v.text.c_str();
      const Hid mem = string_type(H5T_VARIABLE);
      H5Dwrite(dset, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p);
    }
  }

  // The elements an edit of values touches.
  std::vector<std::size_t> selection(std::size_t n) {
    std::vector<std::size_t> s;
    if (n == 0) return s;
    switch (in_.ConsumeIntegralInRange<int>(0, 4)) {
      case 0: s.push_back(in_.ConsumeIntegral<std::uint32_t>() % n); break;
      case 1: for (std::size_t i = 0; i < n; ++i) s.push_back(i); break;
      case 2: s.push_back(0); break;
      case 3: s.push_back(n - 1); break;
      default: for (std::size_t i = 0; i < n; i += 2) s.push_back(i); break;
    }
    return s;
  }

  void resize(Values& v, std::size_t n) {
    const std::size_t row = v.dims.size() > 1 ? v.count() / std::max<std::size_t>(1, v.dims[0]) : 1;
    if (v.dims.empty()) v.dims.push_back(1);
    v.dims[0] = n;
    const std::size_t total = n * row;
    if (v.cls == H5T_FLOAT) v.reals.resize(total, v.reals.empty() ? 0.0 : v.reals.back());
    if (v.cls == H5T_INTEGER) v.ints.resize(total, v.ints.empty() ? 0 : v.ints.back());
  }

  void dataset_edit(int op, const std::string& path) {
    if (op == 0) {
      H5Ldelete(f_, path.c_str(), H5P_DEFAULT);
      return;
    }
    if (op == 8) {  // a group instead
      if (H5Ldelete(f_, path.c_str(), H5P_DEFAULT) >= 0) H5Gclose(H5Gcreate2(f_, path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      return;
    }
    if (op == 9) {  // a copy of another dataset instead
      const std::string& from = datasets_[in_.ConsumeIntegral<std::uint16_t>() % datasets_.size()];
      if (from == path) return;
      if (H5Ldelete(f_, path.c_str(), H5P_DEFAULT) >= 0)
        H5Ocopy(f_, from.c_str(), f_, path.c_str(), H5P_DEFAULT, H5P_DEFAULT);
      return;
    }
    Values v;
    if (!read(path, v)) return;
    if (v.cls == H5T_STRING) {
      string_edit(v.text);
      write(path, v);
      return;
    }
    const std::size_t n = v.count();
    switch (op) {
      case 1:  // values
        if (v.cls == H5T_FLOAT) {
          const std::vector<std::size_t> s = selection(n);
          const double x = pick_double(in_, s.empty() ? 0.0 : v.reals[s[0]]);
          for (std::size_t i : s) v.reals[i] = x;
        } else {
          const std::vector<std::size_t> s = selection(n);
          const std::uint64_t x = pick_uint(in_, s.empty() ? 0 : v.ints[s[0]]);
          for (std::size_t i : s) v.ints[i] = x;
        }
        break;
      case 2: {  // one element copied onto another (duplicate ids), or two swapped
        if (n < 2) return;
        const std::size_t i = in_.ConsumeIntegral<std::uint32_t>() % n, j = in_.ConsumeIntegral<std::uint32_t>() % n;
        const bool swap = in_.ConsumeBool();
        if (v.cls == H5T_FLOAT) {
          if (swap) std::swap(v.reals[i], v.reals[j]); else v.reals[i] = v.reals[j];
        } else {
          if (swap) std::swap(v.ints[i], v.ints[j]); else v.ints[i] = v.ints[j];
        }
        break;
      }
      case 3:  // reversed
        std::reverse(v.reals.begin(), v.reals.end());
        std::reverse(v.ints.begin(), v.ints.end());
        break;
      case 4: {  // another length
        const std::size_t n0 = v.dims.empty() ? 1 : v.dims[0];
        switch (in_.ConsumeIntegralInRange<int>(0, 6)) {
          case 0: resize(v, n0 > 0 ? n0 - 1 : 0); break;
          case 1: resize(v, n0 + 1); break;
          case 2: resize(v, 0); break;
          case 3: resize(v, 1); break;
          case 4: resize(v, n0 / 2); break;
          case 5: resize(v, n0 + in_.ConsumeIntegralInRange<std::size_t>(2, 4096)); break;
          default:  // 2^40 rows claimed, none stored
            if (v.dims.empty()) v.dims.push_back(1);
            write(path, v, true);
            return;
        }
        break;
      }
      case 5: {  // another type
        Values w;
        w.dims = v.dims;
        w.chunked = v.chunked;
        w.chunk0 = v.chunk0;
        const int to = in_.ConsumeIntegralInRange<int>(0, 4);
        if (to == 4) {  // a scalar string
          w.cls = H5T_STRING;
          w.file_type.id = new_string_type(H5T_VARIABLE);
          w.dims.clear();
          w.chunked = false;
          w.text = "1";
        } else if (to == 3) {  // float32
          w.cls = H5T_FLOAT;
          w.file_type.id = H5Tcopy(H5T_IEEE_F32LE);
          w.reals = v.cls == H5T_FLOAT ? v.reals : std::vector<double>(v.ints.begin(), v.ints.end());
        } else if (v.cls == H5T_FLOAT) {  // integers
          w.cls = H5T_INTEGER;
          w.file_type.id = H5Tcopy(to == 0 ? H5T_STD_U64LE : to == 1 ? H5T_STD_I64LE : H5T_STD_U8LE);
          for (double x : v.reals) w.ints.push_back(to_uint(x));
        } else {  // floats, or another integer width
          if (to == 0) {
            w.cls = H5T_FLOAT;
            w.file_type.id = H5Tcopy(H5T_IEEE_F64LE);
            w.reals.assign(v.ints.begin(), v.ints.end());
          } else {
            w.cls = H5T_INTEGER;
            w.file_type.id = H5Tcopy(to == 1 ? H5T_STD_I64LE : H5T_STD_U8LE);
            w.ints = v.ints;
          }
        }
        write(path, w);
        return;
      }
      case 6: {  // another rank
        const int to = in_.ConsumeIntegralInRange<int>(0, 3);
        if (to == 0) {  // a scalar: the first value
          v.dims.clear();
          v.chunked = false;
          v.reals.resize(std::min<std::size_t>(v.reals.size(), 1));
          v.ints.resize(std::min<std::size_t>(v.ints.size(), 1));
          if (n == 0) return;
        } else if (to == 1) {
          v.dims = {n, 1};
        } else if (to == 2) {
          v.dims = {1, n};
        } else if (v.dims.size() == 1) {
          resize(v, n / 2 * 2);
          v.dims = {n / 2, 2};
        } else {
          v.dims = {n};
        }
        break;
      }
      default: {  // 7: every value scaled, or shifted
        const double factor = pick_double(in_, 1.0);
        for (double& x : v.reals) x *= factor;
        const std::uint64_t shift = pick_uint(in_, 0);
        for (std::uint64_t& x : v.ints) x += shift;
        break;
      }
    }
    write(path, v);
  }

  void string_edit(std::string& s) {
    switch (in_.ConsumeIntegralInRange<int>(0, 4)) {
      case 0: s.resize(in_.ConsumeIntegralInRange<std::size_t>(0, s.size())); break;
      case 1: s = in_.ConsumeRandomLengthString(256); break;
      case 2: s.insert(in_.ConsumeIntegralInRange<std::size_t>(0, s.size()), in_.ConsumeRandomLengthString(64)); break;
      default: {  // a line deleted (3) or doubled (4)
        std::vector<std::string> lines;
        std::size_t at = 0;
        while (at <= s.size()) {
          const std::size_t end = std::min(s.find('\n', at), s.size());
          lines.push_back(s.substr(at, end - at));
          at = end + 1;
        }
        const std::size_t k = in_.ConsumeIntegral<std::uint16_t>() % lines.size();
        if (in_.ConsumeBool()) lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(k));
        else lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(k), lines[k]);
        s.clear();
        for (const std::string& l : lines) s += l + "\n";
      }
    }
  }

  // ---- Groups.
  static bool nested(const std::string& a, const std::string& b) {  // b is a or under it
    return a == "/" || b == "/" || b == a || (b.size() > a.size() && b.compare(0, a.size(), a) == 0 && b[a.size()] == '/');
  }

  void group_edit(int op, const std::string& path) {
    if (op == 0) {
      H5Ldelete(f_, path.c_str(), H5P_DEFAULT);
    } else if (op == 1) {  // a scalar dataset instead
      if (H5Ldelete(f_, path.c_str(), H5P_DEFAULT) < 0) return;
      Hid space(H5Screate(H5S_SCALAR));
      Hid d(H5Dcreate2(f_, path.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      const double zero = 0;
      if (d.ok()) H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &zero);
    } else {  // a copy of another group (a sibling's state, an older snapshot)
      const std::string& from = groups_[in_.ConsumeIntegral<std::uint16_t>() % groups_.size()];
      if (nested(from, path) || nested(path, from)) return;
      if (H5Ldelete(f_, path.c_str(), H5P_DEFAULT) >= 0) H5Ocopy(f_, from.c_str(), f_, path.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    }
  }

  // ---- Attributes.
  void write_attr(const std::string& object, const std::string& name, hid_t type, hid_t space, const void* data) {
    Hid obj(H5Oopen(f_, object.c_str(), H5P_DEFAULT));
    if (!obj.ok()) return;
    if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
    Hid a(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT));
    if (a.ok()) H5Awrite(a, type, data);
  }
  void write_attr(const std::string& object, const std::string& name, double x) {
    Hid space(H5Screate(H5S_SCALAR));
    write_attr(object, name, H5T_NATIVE_DOUBLE, space, &x);
  }
  void write_attr(const std::string& object, const std::string& name, std::uint64_t x) {
    Hid space(H5Screate(H5S_SCALAR));
    write_attr(object, name, H5T_NATIVE_UINT64, space, &x);
  }
  void write_attr(const std::string& object, const std::string& name, const std::string& s, bool fixed = false) {
    Hid space(H5Screate(H5S_SCALAR));
    if (fixed) {
      const Hid type = string_type(std::max<std::size_t>(1, s.size()));
      std::string padded = s;
      padded.resize(std::max<std::size_t>(1, s.size()), '\0');
      write_attr(object, name, type, space, padded.data());
      return;
    }
    const Hid type = string_type(H5T_VARIABLE);
    const char* p = s.c_str();
    write_attr(object, name, type, space, &p);
  }

  // The attribute's class, and its value as a number or a string.
  H5T_class_t read_attr(const Attribute& at, double& real, std::uint64_t& uint, std::string& text) {
    Hid a(H5Aopen_by_name(f_, at.object.c_str(), at.name.c_str(), H5P_DEFAULT, H5P_DEFAULT));
    if (!a.ok()) return H5T_NO_CLASS;
    Hid type(H5Aget_type(a));
    Hid space(H5Aget_space(a));
    if (H5Sget_simple_extent_npoints(space) != 1) return H5T_NO_CLASS;
    const H5T_class_t cls = H5Tget_class(type);
    if (cls == H5T_FLOAT) H5Aread(a, H5T_NATIVE_DOUBLE, &real);
    if (cls == H5T_INTEGER) H5Aread(a, H5T_NATIVE_UINT64, &uint);
    if (cls == H5T_STRING && H5Tis_variable_str(type) > 0) {
      char* p = nullptr;
      const Hid mem = string_type(H5T_VARIABLE);
      if (H5Aread(a, mem, &p) >= 0 && p) text = p;
      H5free_memory(p);
    }
    return cls;
  }

  void attribute_edit(int op, const Attribute& at) {
    double real = 0;
    std::uint64_t uint = 0;
    std::string text;
    const H5T_class_t cls = read_attr(at, real, uint, text);
    switch (op) {
      case 0: {
        Hid obj(H5Oopen(f_, at.object.c_str(), H5P_DEFAULT));
        if (obj.ok()) H5Adelete(obj, at.name.c_str());
        return;
      }
      case 1:  // another value of its type
        if (cls == H5T_FLOAT) write_attr(at.object, at.name, pick_double(in_, real));
        if (cls == H5T_INTEGER) write_attr(at.object, at.name, pick_uint(in_, uint));
        if (cls == H5T_STRING) {
          switch (in_.ConsumeIntegralInRange<int>(0, 5)) {
            case 0: text.clear(); break;
            case 1: if (!text.empty()) text[in_.ConsumeIntegral<std::uint16_t>() % text.size()] ^= 1; break;
            case 2: text = in_.ConsumeRandomLengthString(64); break;
            case 3: text = text == "ripples-bed" ? "ripples-checkpoint" : "ripples-bed"; break;
            case 4: text += "x"; break;
            default: write_attr(at.object, at.name, text, true); return;  // a fixed-length string
          }
          write_attr(at.object, at.name, text);
        }
        return;
      case 2: {  // another type
        switch (in_.ConsumeIntegralInRange<int>(0, 4)) {
          case 0: write_attr(at.object, at.name, std::string("1")); break;
          case 1: write_attr(at.object, at.name, cls == H5T_INTEGER ? static_cast<double>(uint) + 0.5 : pick_double(in_, real)); break;
          case 2: {
            const std::int64_t minus = -1 - static_cast<std::int64_t>(in_.ConsumeIntegral<std::uint8_t>());
            Hid space(H5Screate(H5S_SCALAR));
            write_attr(at.object, at.name, H5T_NATIVE_INT64, space, &minus);
            break;
          }
          case 3: write_attr(at.object, at.name, pick_uint(in_, to_uint(real))); break;
          default: {  // two values
            const hsize_t two = 2;
            Hid space(H5Screate_simple(1, &two, nullptr));
            const double values[2] = {real, real};
            write_attr(at.object, at.name, H5T_NATIVE_DOUBLE, space, values);
          }
        }
        return;
      }
      default: {  // 3, 4: this attribute added to another object
        std::vector<std::string> objects = datasets_;
        objects.insert(objects.end(), groups_.begin(), groups_.end());
        const std::string& to = objects[in_.ConsumeIntegral<std::uint16_t>() % objects.size()];
        if (cls == H5T_FLOAT) write_attr(to, at.name, pick_double(in_, real));
        else if (cls == H5T_INTEGER) write_attr(to, at.name, pick_uint(in_, uint));
        else write_attr(to, at.name, text);
      }
    }
  }

  hid_t f_;
  FuzzedDataProvider& in_;
  std::vector<std::string> datasets_, groups_;
  std::vector<Attribute> attrs_;
};

}  // namespace detail

// The whole file as bytes (a base file, read once at start-up).
inline std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> bytes;
  if (in) bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (!in || bytes.empty()) {
    std::fprintf(stderr, "fuzz: cannot read %s\n", path.c_str());
    std::abort();
  }
  return bytes;
}

inline void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
}

// Seals an edited bed or checkpoint again, as ripples seals the files it writes (seal_file wants
// the user block empty: the old header is cleared first, as fuzz/seal.py overwrites it).
inline void reseal(const std::string& path) {
  {
    std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
    const std::string zeros(kSealBlockSize, '\0');
    f.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
    if (!f) {
      std::fprintf(stderr, "fuzz: cannot clear the header of %s\n", path.c_str());
      std::abort();
    }
  }
  seal_file(path);
}

// Applies up to kMaxEdits edits decoded from `in` to the HDF5 file at path (a valid one); returns
// false if HDF5 could not open it (then the target skips the input). An edit after which HDF5
// cannot close the file is a defect of the editor: it aborts.
inline bool edit_h5(const std::string& path, FuzzedDataProvider& in) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const detail::Hid fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl);
  if (f < 0) return false;
  {
    detail::Editor editor(f, in);
    const int edits = in.ConsumeIntegralInRange<int>(1, kMaxEdits);
    for (int k = 0; k < edits && (k == 0 || in.remaining_bytes() > 0); ++k) editor.edit();
  }
  if (H5Fclose(f) >= 0) return true;
  std::fprintf(stderr, "fuzz: the edits left %s unclosable (an edit to skip)\n", path.c_str());
  std::abort();
}

}  // namespace ripples::fuzz
