// RunOutput, save_bed and load_bed. Files are read back with the raw HDF5 C API, independently of
// the library's own helpers.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "ripples/io/run_output.hpp"
#include "ripples/io/sealed_file.hpp"
#include "ripples/version.hpp"

namespace ripples {
namespace {

namespace fs = std::filesystem;

// ---- Raw HDF5 reading.

struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id >= 0) close(id);
  }
  operator hid_t() const { return id; }
};

template <class T>
hid_t native() {
  if constexpr (std::is_same_v<T, double>) return H5T_NATIVE_DOUBLE;
  if constexpr (std::is_same_v<T, std::uint64_t>) return H5T_NATIVE_UINT64;
  if constexpr (std::is_same_v<T, std::uint8_t>) return H5T_NATIVE_UINT8;
}

struct Read {
  std::vector<hsize_t> dims, max_dims;
};

// Reads dataset `name` whole, checking that it is stored as T; dims and max dims into *shape.
template <class T>
std::vector<T> read(hid_t file, const std::string& name, Read* shape = nullptr) {
  Handle d(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (d.id < 0) {
    ADD_FAILURE() << "no dataset " << name;
    return {};
  }
  Handle type(H5Dget_type(d), H5Tclose);
  EXPECT_GT(H5Tequal(type, native<T>()), 0) << name << " has the wrong type";
  Handle space(H5Dget_space(d), H5Sclose);
  Read r;
  r.dims.resize(H5Sget_simple_extent_ndims(space));
  r.max_dims.resize(r.dims.size());
  H5Sget_simple_extent_dims(space, r.dims.data(), r.max_dims.data());
  std::vector<T> v(H5Sget_simple_extent_npoints(space));
  if (!v.empty()) {
    EXPECT_GE(H5Dread(d, native<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
  }
  if (shape) *shape = r;
  return v;
}

hsize_t chunk_rows(hid_t file, const std::string& name) {
  Handle d(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
  Handle dcpl(H5Dget_create_plist(d), H5Pclose);
  hsize_t chunk[2] = {0, 0};
  return H5Pget_chunk(dcpl, 2, chunk) > 0 ? chunk[0] : 0;
}

std::string read_vlen_string(hid_t obj, bool attribute, const char* name) {
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem, H5T_VARIABLE);
  H5Tset_cset(mem, H5T_CSET_UTF8);  // as written; HDF5 does not convert between character sets
  char* p = nullptr;
  if (attribute) {
    Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
    EXPECT_GE(H5Aread(a, mem, &p), 0) << name;
  } else {
    Handle d(H5Dopen2(obj, name, H5P_DEFAULT), H5Dclose);
    EXPECT_GE(H5Dread(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p), 0) << name;
  }
  std::string s = p ? p : "<null>";
  H5free_memory(p);
  return s;
}

template <class T>
T read_attr(hid_t obj, const char* name) {
  T v{};
  Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  EXPECT_GE(H5Aread(a, native<T>(), &v), 0) << name;
  return v;
}

// Names of a group's members in creation order (or name order where it is not tracked).
std::vector<std::string> members(hid_t file, const char* group) {
  Handle g(H5Gopen2(file, group, H5P_DEFAULT), H5Gclose);
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->push_back(name);
    return 0;
  };
  if (H5Literate(g, H5_INDEX_CRT_ORDER, H5_ITER_INC, nullptr, collect, &names) < 0) {
    names.clear();
    H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names);
  }
  return names;
}

// ---- Fixtures.

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool bits_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Swaps grains i and j in every array, as a re-ordering of the engine would.
void swap_grains(Grains& g, std::size_t i, std::size_t j) {
  for (auto* v : {&g.x, &g.z, &g.vx, &g.vz, &g.omega, &g.fx, &g.fz, &g.torque, &g.radius,
                  &g.inv_mass, &g.inv_inertia})
    std::swap((*v)[i], (*v)[j]);
  std::swap(g.fixed[i], g.fixed[j]);
  std::swap(g.id[i], g.id[j]);
}

Grains three_grains() {
  Grains g;
  g.add(1.0, 0.5, 0.5, 0, 0, 0, /*is_fixed=*/true);
  g.add(0.9, 1.25, 2.0, 0.3, -0.4, 1.1);
  g.add(1.1, 2.5, 3.0, -0.0, 0.5, -0.7);  // -0.0: the round trip must keep the sign bit
  g.id = {10, 3, 7};
  return g;
}

class IoTest : public ::testing::Test {
 protected:
  IoTest()
      : dir_(fs::temp_directory_path() /
             ("ripples_io_" + std::to_string(::getpid()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name())) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~IoTest() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path dir_;
};

// ---- Run file.

const std::vector<std::string> kSeries = {"time", "kinetic_energy", "flux"};
const std::vector<std::vector<double>> kRows = {{0, 1.5, -2}, {0.25, 2.5, 1e-300}, {0.5, 3.5, 7}};
const std::string kConfig = "[run]\nname = \"test\" # \xc3\xa9\n";

// Writes run.h5: three rows, snapshots of 3 then 4 grains (re-ordered), two tracked grains.
// Returns the grains of each snapshot.
std::pair<Grains, Grains> write_run(const std::string& path) {
  Grains a = three_grains();
  Grains b = a;
  swap_grains(b, 1, 2);
  b.x[2] += 0.125;
  b.add(0.8, 3.0, 4.0, 0.1, 0.2, 0.3);
  b.id[3] = 42;

  RunOutput out(path, kConfig, kSeries);
  EXPECT_EQ(out.path(), path);
  for (const auto& row : kRows) out.append_row(row);
  const std::vector<std::uint64_t> tracked = {3, 7};
  out.set_tracks(tracked);
  out.append_track_sample(0.0, a, std::vector<std::size_t>{1, 2});
  out.write_snapshot(0, 0.0, a);
  out.append_track_sample(0.5, b, std::vector<std::size_t>{2, 1});
  out.write_snapshot(100, 0.5, b);
  out.flush();
  EXPECT_EQ(out.snapshot_count(), 2u);
  return {a, b};
}

void expect_snapshot(hid_t f, const std::string& group, std::uint64_t step, double time,
                     const Grains& g) {
  SCOPED_TRACE(group);
  const std::size_t n = g.size();
  Handle h(H5Gopen2(f, group.c_str(), H5P_DEFAULT), H5Gclose);
  EXPECT_EQ(read_attr<std::uint64_t>(h, "step"), step);
  EXPECT_EQ(read_attr<double>(h, "time"), time);
  std::vector<double> position, velocity, diameter;
  for (std::size_t i = 0; i < n; ++i) {
    position.insert(position.end(), {g.x[i], 0.0, g.z[i]});
    velocity.insert(velocity.end(), {g.vx[i], 0.0, g.vz[i]});
    diameter.push_back(g.diameter(i));
  }
  Read shape;
  EXPECT_TRUE(bits_equal(read<double>(f, group + "/position", &shape), position));
  EXPECT_EQ(shape.dims, (std::vector<hsize_t>{n, 3}));
  EXPECT_TRUE(bits_equal(read<double>(f, group + "/velocity", &shape), velocity));
  EXPECT_EQ(shape.dims, (std::vector<hsize_t>{n, 3}));
  EXPECT_TRUE(bits_equal(read<double>(f, group + "/spin", &shape), g.omega));
  EXPECT_EQ(shape.dims, (std::vector<hsize_t>{n}));
  EXPECT_TRUE(bits_equal(read<double>(f, group + "/diameter"), diameter));
  EXPECT_EQ(read<std::uint64_t>(f, group + "/id"), g.id);
  EXPECT_EQ(read<std::uint8_t>(f, group + "/fixed"), g.fixed);
}

TEST_F(IoTest, RunFileHoldsEveryValue) {
  const std::string path = file("run.h5");
  const auto [a, b] = write_run(path);

  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  ASSERT_GE(f.id, 0);
  EXPECT_EQ(read_vlen_string(f, true, "ripples_version"), version);
  EXPECT_EQ(read_vlen_string(f, true, "git_hash"), git_hash);
  EXPECT_EQ(read_vlen_string(f, true, "units"), "d, sqrt(d/g), m");
  EXPECT_EQ(read_vlen_string(f, false, "config"), kConfig);

  EXPECT_EQ(members(f, "/timeseries"), kSeries);  // in the order given
  for (std::size_t c = 0; c < kSeries.size(); ++c) {
    const std::string name = "/timeseries/" + kSeries[c];
    Read shape;
    const auto values = read<double>(f, name, &shape);
    ASSERT_EQ(values.size(), kRows.size()) << name;
    for (std::size_t r = 0; r < kRows.size(); ++r) EXPECT_EQ(values[r], kRows[r][c]) << name;
    EXPECT_EQ(shape.max_dims, (std::vector<hsize_t>{H5S_UNLIMITED})) << name;
    EXPECT_EQ(chunk_rows(f, name), 1024u) << name;
  }

  EXPECT_EQ(members(f, "/snapshots"), (std::vector<std::string>{"000000", "000001"}));
  expect_snapshot(f, "/snapshots/000000", 0, 0.0, a);
  expect_snapshot(f, "/snapshots/000001", 100, 0.5, b);

  EXPECT_EQ(read<std::uint64_t>(f, "/tracks/ids"), (std::vector<std::uint64_t>{3, 7}));
  Read shape;
  EXPECT_EQ(read<double>(f, "/tracks/time", &shape), (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(shape.max_dims, (std::vector<hsize_t>{H5S_UNLIMITED}));
  // Row t, column k: the grain with id ids[k] at sample t; a[1], a[2] then b[2], b[1].
  const std::vector<std::pair<const char*, const std::vector<double> Grains::*>> fields = {
      {"x", &Grains::x},
      {"z", &Grains::z},
      {"vx", &Grains::vx},
      {"vz", &Grains::vz},
      {"omega", &Grains::omega}};
  for (const auto& [name, member] : fields) {
    const std::string path_in_file = std::string("/tracks/") + name;
    const std::vector<double> expected = {(a.*member)[1], (a.*member)[2], (b.*member)[2],
                                          (b.*member)[1]};
    EXPECT_TRUE(bits_equal(read<double>(f, path_in_file, &shape), expected)) << name;
    EXPECT_EQ(shape.dims, (std::vector<hsize_t>{2, 2})) << name;
    EXPECT_EQ(shape.max_dims, (std::vector<hsize_t>{H5S_UNLIMITED, 2})) << name;
    EXPECT_GT(chunk_rows(f, path_in_file), 1u) << name;
  }
}

// Tags must nest and close; returns the first problem, or "" for a well-formed document.
std::string xml_problem(const std::string& s) {
  std::vector<std::string> open;
  for (std::size_t i = s.find('<'); i != std::string::npos; i = s.find('<', i + 1)) {
    const std::size_t end = s.find('>', i);
    if (end == std::string::npos) return "unterminated tag";
    const std::string tag = s.substr(i + 1, end - i - 1);
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) return "unexpected <" + tag + ">";
      open.pop_back();
    } else if (tag.back() != '/') {
      open.push_back(tag.substr(0, tag.find_first_of(" \t\n")));
    }
  }
  return open.empty() ? "" : "unclosed <" + open.back() + ">";
}

TEST_F(IoTest, XdmfListsEverySnapshot) {
  const std::string path = file("run.h5");
  {  // An XDMF file of an earlier run is replaced, not appended to.
    std::ofstream(file("run.xdmf")) << "stale";
  }
  const auto [a, b] = write_run(path);
  EXPECT_EQ(listing(), (std::vector<std::string>{"run.h5", "run.xdmf"}));  // no temporaries

  const std::string xml = slurp(file("run.xdmf"));
  EXPECT_EQ(xml_problem(xml), "");
  EXPECT_NE(xml.find("<Xdmf Version=\"3.0\""), std::string::npos);
  EXPECT_NE(xml.find("CollectionType=\"Temporal\""), std::string::npos);
  EXPECT_EQ(xml.find(dir_.string()), std::string::npos) << "references must be relative";

  const std::regex grid(
      "<Grid Name=\"(\\d{6})\" GridType=\"Uniform\">\\s*<Time Value=\"([^\"]+)\"/>\\s*"
      "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"(\\d+)\"");
  std::vector<std::string> grids;
  for (std::sregex_iterator m(xml.begin(), xml.end(), grid), e; m != e; ++m)
    grids.push_back((*m)[1].str() + " t=" + (*m)[2].str() + " n=" + (*m)[3].str());
  EXPECT_EQ(grids, (std::vector<std::string>{"000000 t=0 n=3", "000001 t=0.5 n=4"}));

  // Every DataItem names a dataset of run.h5 with the declared dimensions; all are there.
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  const std::regex item("<DataItem Dimensions=\"([\\d ]+)\"[^>]*Format=\"HDF\">run\\.h5:([^<]+)<");
  std::vector<std::string> refs;
  for (std::sregex_iterator m(xml.begin(), xml.end(), item), e; m != e; ++m) {
    const std::string dataset = (*m)[2];
    refs.push_back(dataset);
    Handle d(H5Dopen2(f, dataset.c_str(), H5P_DEFAULT), H5Dclose);
    ASSERT_GE(d.id, 0) << dataset;
    Handle space(H5Dget_space(d), H5Sclose);
    std::vector<hsize_t> dims(H5Sget_simple_extent_ndims(space));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    std::string declared;
    for (hsize_t v : dims) declared += (declared.empty() ? "" : " ") + std::to_string(v);
    EXPECT_EQ((*m)[1].str(), declared) << dataset;
  }
  std::vector<std::string> expected;
  for (const char* s : {"000000", "000001"})
    for (const char* d : {"position", "diameter", "velocity", "spin", "id", "fixed"})
      expected.push_back(std::string("/snapshots/") + s + "/" + d);
  EXPECT_EQ(refs, expected);
  for (const char* attribute : {"diameter", "velocity", "spin", "id", "fixed"})
    EXPECT_NE(xml.find(std::string("<Attribute Name=\"") + attribute + "\""), std::string::npos);
  EXPECT_NE(xml.find("<Attribute Name=\"velocity\" AttributeType=\"Vector\""), std::string::npos);
  EXPECT_NE(xml.find("<Geometry GeometryType=\"XYZ\">"), std::string::npos);
}

TEST_F(IoTest, XdmfNameForOtherExtensions) {
  RunOutput(file("run.hdf5"), "", {"time"}).write_snapshot(0, 0, three_grains());
  EXPECT_TRUE(fs::exists(file("run.hdf5.xdmf")));
}

TEST_F(IoTest, H5pyReadsTheLayout) {
  if (std::system("/usr/bin/python3 -c 'import h5py, numpy' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 with h5py and numpy is not available";
  const std::string path = file("run.h5");
  write_run(path);
  const std::string script =
      std::string(RIPPLES_TEST_DATA_DIR) + "/../../scripts/check_h5py_layout.py";
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " " + path + " >/dev/null").c_str()), 0);
  // A file that is not a run file fails the check.
  save_bed(file("bed.h5"), three_grains(), {10, 20, "flat"});
  EXPECT_NE(std::system(
                ("/usr/bin/python3 " + script + " " + file("bed.h5") + " >/dev/null 2>&1").c_str()),
            0);
}

TEST_F(IoTest, EmptyGrainsAndTracks) {
  const std::string path = file("run.h5");
  {
    RunOutput out(path, "", {"time"});
    out.set_tracks({});
    out.append_track_sample(1.0, Grains{}, {});
    out.write_snapshot(3, 1.0, Grains{});
  }
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  Read shape;
  EXPECT_TRUE(read<double>(f, "/snapshots/000000/position", &shape).empty());
  EXPECT_EQ(shape.dims, (std::vector<hsize_t>{0, 3}));
  EXPECT_TRUE(read<double>(f, "/tracks/x", &shape).empty());
  EXPECT_EQ(shape.dims, (std::vector<hsize_t>{1, 0}));
}

TEST_F(IoTest, RunOutputRefusesBadUse) {
  EXPECT_THROW(RunOutput(file("a.h5"), "", {"flux"}), std::invalid_argument);
  RunOutput out(file("b.h5"), "", {"time", "flux"});
  EXPECT_THROW(out.append_row(std::vector<real>{1.0}), std::invalid_argument);
  const Grains g = three_grains();
  EXPECT_THROW(out.append_track_sample(0, g, {}), std::logic_error);
  const std::vector<std::uint64_t> ids = {3};
  out.set_tracks(ids);
  EXPECT_THROW(out.set_tracks(ids), std::logic_error);
  EXPECT_THROW(out.append_track_sample(0, g, std::vector<std::size_t>{0}), std::invalid_argument);
}

TEST_F(IoTest, RunOutputFailureNamesTheFile) {
  const std::string path = file("missing_dir/run.h5");
  ::testing::internal::CaptureStderr();
  try {
    RunOutput out(path, "", {"time"});
    ADD_FAILURE() << "created " << path;
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("create"), std::string::npos) << e.what();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "HDF5 printed its error stack";
}

// ---- Bed file.

TEST_F(IoTest, BedRoundTripIsBitExact) {
  const std::string path = file("bed.h5");
  const Grains g = three_grains();
  save_bed(path, g, {340.5, 100, "rough"});
  EXPECT_EQ(listing(), (std::vector<std::string>{"bed.h5"}));  // no temporaries

  BedFileInfo info;
  const Grains r = load_bed(path, &info);
  EXPECT_EQ(info.lx, 340.5);
  EXPECT_EQ(info.height, 100);
  EXPECT_EQ(info.floor, "rough");
  for (auto member : {&Grains::x, &Grains::z, &Grains::vx, &Grains::vz, &Grains::omega,
                      &Grains::radius, &Grains::inv_mass, &Grains::inv_inertia})
    EXPECT_TRUE(bits_equal(r.*member, g.*member));
  EXPECT_EQ(r.fixed, g.fixed);
  EXPECT_EQ(r.id, g.id);
  EXPECT_TRUE(std::signbit(r.vx[2]));

  save_bed(path, Grains{}, {1, 1, "flat"});  // replaces the file
  EXPECT_EQ(load_bed(path, nullptr).size(), 0u);
}

// Seals an edited file again: its header zeroed, then written as save_bed does.
void reseal(const std::string& path) {
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    const std::string zeros(kSealBlockSize, '\0');
    f.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
    ASSERT_TRUE(f.good());
  }
  seal_file(path);
}

// Opens a saved bed read-write and applies `edit` to it, then seals it again (otherwise load_bed
// refuses it for its checksum before it reads the edited contents).
void edit_bed(const std::string& path, const std::function<void(hid_t)>& edit) {
  {
    Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_GE(f.id, 0);
    edit(f);
  }
  reseal(path);
}

template <class T = double>
void replace_vector(hid_t f, const char* name, const std::vector<T>& v) {
  H5Ldelete(f, name, H5P_DEFAULT);
  const hsize_t n = v.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle d(H5Dcreate2(f, name, native<T>(), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           H5Dclose);
  ASSERT_GE(H5Dwrite(d, native<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
}

void replace_attr(hid_t f, const char* name, hid_t type, const void* value) {
  H5Adelete(f, name);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(f, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  ASSERT_GE(H5Awrite(a, type, value), 0);
}

void expect_refused(const std::string& path, const std::string& problem) {
  ::testing::internal::CaptureStderr();
  try {
    load_bed(path, nullptr);
    ADD_FAILURE() << "loaded " << path << ", expected: " << problem;
  } catch (const IoError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(problem), std::string::npos) << what;
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "HDF5 printed its error stack";
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0) << "HDF5 objects left open";
}

TEST_F(IoTest, LoadBedRefusesBadFiles) {
  const std::string path = file("bed.h5");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::int32_t version2 = 2;
  const double zero = 0;
  const struct {
    const char* problem;
    std::function<void(hid_t)> edit;
  } cases[] = {
      {"missing attribute format", [](hid_t f) { H5Adelete(f, "format"); }},
      {"format_version 2",
       [&](hid_t f) { replace_attr(f, "format_version", H5T_NATIVE_INT32, &version2); }},
      {"missing attribute format_version", [](hid_t f) { H5Adelete(f, "format_version"); }},
      {"lx", [&](hid_t f) { replace_attr(f, "lx", H5T_NATIVE_DOUBLE, &zero); }},
      {"missing dataset /grains/vz", [](hid_t f) { H5Ldelete(f, "/grains/vz", H5P_DEFAULT); }},
      {"missing dataset /grains/id", [](hid_t f) { H5Ldelete(f, "/grains/id", H5P_DEFAULT); }},
      {"missing dataset /grains/x", [](hid_t f) { H5Ldelete(f, "/grains", H5P_DEFAULT); }},
      {"/grains/z has 2 entries",
       [](hid_t f) {
         replace_vector(f, "/grains/z", {1, 2});
       }},
      {"/grains/vx[1] is not finite",
       [&](hid_t f) {
         replace_vector(f, "/grains/vx", {0, nan, 0});
       }},
      {"/grains/x[2] is not finite",
       [&](hid_t f) {
         replace_vector(f, "/grains/x", {0, 1, inf});
       }},
      {"/grains/diameter[0] is not positive",
       [](hid_t f) {
         replace_vector(f, "/grains/diameter", {0, 1, 1});
       }},
      {"/grains/fixed[1] is neither 0 nor 1",
       [](hid_t f) {
         replace_vector<std::uint8_t>(f, "/grains/fixed", {0, 2, 0});
       }},
      {"grain id 5 appears twice",
       [](hid_t f) {
         replace_vector<std::uint64_t>(f, "/grains/id", {5, 6, 5});
       }},
      {"/grains/omega is not a 1-D floating-point",
       [](hid_t f) {
         H5Ldelete(f, "/grains/omega", H5P_DEFAULT);
         H5Lcreate_hard(f, "/grains/id", f, "/grains/omega", H5P_DEFAULT, H5P_DEFAULT);
       }},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.problem);
    save_bed(path, three_grains(), {10, 20, "flat"});
    edit_bed(path, c.edit);
    expect_refused(path, c.problem);
  }

  expect_refused(file("nothing.h5"), "no such file");
  std::ofstream(file("text.h5")) << "x, z\n1, 2\n";
  expect_refused(file("text.h5"), "not an HDF5 file");
  {  // An HDF5 file that is not a bed.
    RunOutput out(file("run.h5"), "", {"time"});
  }
  expect_refused(file("run.h5"), "was not written by ripples (no ripples header)");
}

TEST_F(IoTest, LoadBedReadsAnyStringType) {
  const std::string path = file("bed.h5");
  save_bed(path, three_grains(), {10, 20, "flat"});
  edit_bed(path, [](hid_t f) {  // fixed-length ASCII, as numpy.bytes_ from h5py
    Handle fixed(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(fixed, 11);
    H5Tset_strpad(fixed, H5T_STR_NULLPAD);
    replace_attr(f, "format", fixed, "ripples-bed");
    Handle vlen(H5Tcopy(H5T_C_S1), H5Tclose);  // variable-length ASCII
    H5Tset_size(vlen, H5T_VARIABLE);
    const char* floor = "rough";
    replace_attr(f, "floor", vlen, &floor);
  });
  BedFileInfo info;
  EXPECT_EQ(load_bed(path, &info).size(), 3u);
  EXPECT_EQ(info.floor, "rough");
}

TEST_F(IoTest, LoadBedRefusesTruncatedFiles) {
  Grains g;
  for (int i = 0; i < 2000; ++i) g.add(1.0, 0.5 * i, 1.0 + (i % 7), 0.1, 0.2, 0.3, i < 100);
  const std::string path = file("bed.h5");
  save_bed(path, g, {1000, 100, "rough"});
  const auto size = fs::file_size(path);
  for (auto keep : {size / 2, size / 4, 3 * size / 4, size - 1, std::uintmax_t{100}}) {
    SCOPED_TRACE(keep);
    save_bed(path, g, {1000, 100, "rough"});
    fs::resize_file(path, keep);
    expect_refused(path, fmt::format("is truncated: {} of {} bytes", keep, size));
  }
}

}  // namespace
}  // namespace ripples
