#include "ripples/io/run_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "ripples/io/atomic_file.hpp"
#include "ripples/io/checkpoint.hpp"
#include "ripples/io/h5.hpp"
#include "ripples/version.hpp"

namespace ripples {
namespace {

constexpr hsize_t kSeriesChunkRows = 1024;
// A track chunk holds at most this many values (256 KiB), well inside HDF5's 1 MiB chunk cache,
// so appending a sample does not rewrite a whole chunk on disk.
constexpr hsize_t kTrackChunkValues = 32768;
constexpr std::array<const char*, 5> kTrackFields = {"x", "z", "vx", "vz", "omega"};

struct SnapshotEntry {
  std::string name;  // "000003"
  real time;
  std::size_t n;
};

std::string xdmf_path_for(const std::string& path) {
  std::filesystem::path p(path);
  return p.extension() == ".h5" ? p.replace_extension(".xdmf").string() : path + ".xdmf";
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// XDMF 3 (ParaView's Xdmf3ReaderS): a temporal collection of one Polyvertex grid per snapshot,
// whose heavy data stays in h5_name, a path relative to the XDMF file.
std::string xdmf_document(const std::string& h5_name, const std::vector<SnapshotEntry>& snaps) {
  std::string doc =
      "<?xml version=\"1.0\" ?>\n"
      "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      "<Xdmf Version=\"3.0\">\n"
      " <Domain>\n"
      "  <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  const std::string file = xml_escape(h5_name);
  for (const SnapshotEntry& s : snaps) {
    auto item = [&](const char* field, bool vector, const char* type, int precision) {
      return fmt::format(
          "<DataItem Dimensions=\"{}{}\" NumberType=\"{}\" Precision=\"{}\" "
          "Format=\"HDF\">{}:/snapshots/{}/{}</DataItem>",
          s.n, vector ? " 3" : "", type, precision, file, s.name, field);
    };
    auto attribute = [&](const char* field, bool vector, const char* type, int precision) {
      return fmt::format(
          "    <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">\n     {}\n"
          "    </Attribute>\n",
          field, vector ? "Vector" : "Scalar", item(field, vector, type, precision));
    };
    doc += fmt::format(
        "   <Grid Name=\"{}\" GridType=\"Uniform\">\n"
        "    <Time Value=\"{}\"/>\n"
        "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" "
        "NodesPerElement=\"1\"/>\n"
        "    <Geometry GeometryType=\"XYZ\">\n     {}\n    </Geometry>\n",
        s.name, s.time, s.n, item("position", true, "Float", 8));
    doc += attribute("diameter", false, "Float", 8);
    doc += attribute("velocity", true, "Float", 8);
    doc += attribute("spin", false, "Float", 8);
    // VTK has no unsigned 64-bit XDMF type: id is declared Int 8, and HDF5 converts on reading.
    doc += attribute("id", false, "Int", 8);
    doc += attribute("fixed", false, "UChar", 1);
    doc += "   </Grid>\n";
  }
  return doc + "  </Grid>\n </Domain>\n</Xdmf>\n";
}

void write_text_atomically(const std::string& path, const std::string& text) {
  AtomicFile file(path);
  std::ofstream out(file.temp_path(), std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw IoError(fmt::format("'{}': cannot write", file.temp_path()));
  file.commit();
}

}  // namespace

struct RunOutput::Impl {
  explicit Impl(h5::File f) : file(std::move(f)), xdmf_path(xdmf_path_for(file.path())) {}

  h5::File file;  // first, so that it closes after the datasets
  std::string xdmf_path;
  // Everything else written, for save_state: the fixed datasets of write_array and the root
  // attributes of write_attribute (the standard ones of the constructor are not listed).
  std::vector<std::string> fixed_names, attribute_names;
  bool resumed = false;
  std::vector<std::string> series_names;  // full dataset paths
  std::vector<h5::Id> series;
  std::vector<SnapshotEntry> snapshots;
  bool tracks_declared = false;
  std::vector<std::uint64_t> track_ids;
  h5::Id track_time;
  std::array<h5::Id, kTrackFields.size()> track_fields;
  struct Table {
    h5::Id dataset;
    std::size_t width;
  };
  std::map<std::string, Table> tables;  // the 2-D datasets of append_array_row
};

namespace {
// Creates the groups on the path of a dataset name ("/a/b/c" creates /a and /a/b).
void create_parents(const h5::File& f, const std::string& name) {
  for (std::size_t pos = name.find('/', 1); pos != std::string::npos; pos = name.find('/', pos + 1)) {
    const std::string group = name.substr(0, pos);
    if (!h5::exists(f, group)) h5::create_group(f, group);
  }
}
}  // namespace

RunOutput::RunOutput(const std::string& path, const std::string& config_toml,
                     std::vector<std::string> series_names) {
  if (series_names.empty() || series_names.front() != "time")
    throw std::invalid_argument("RunOutput: the first time series must be \"time\"");
  impl_ = std::make_unique<Impl>(h5::File::create(path));
  const h5::File& f = impl_->file;
  f.hold_metadata_until_flush();
  h5::write_string(f, "/config", config_toml);
  h5::write_attr(f, f, "ripples_version", std::string(version));
  h5::write_attr(f, f, "git_hash", std::string(git_hash));
  h5::write_attr(f, f, "units", std::string("d, sqrt(d/g), m"));
  h5::create_group(f, "/timeseries", /*track_order=*/true);  // columns in the order given
  h5::create_group(f, "/snapshots");  // zero-padded names: name order is time order
  h5::create_group(f, "/tracks");
  for (const std::string& name : series_names) {
    impl_->series_names.push_back("/timeseries/" + name);
    impl_->series.push_back(h5::create_dataset(f, impl_->series_names.back(), H5T_NATIVE_DOUBLE,
                                               {0}, kSeriesChunkRows));
  }
  std::error_code ignored;  // an XDMF file of an earlier run would list snapshots we overwrote
  std::filesystem::remove(impl_->xdmf_path, ignored);
}

RunOutput::~RunOutput() = default;

void RunOutput::append_row(std::span<const real> values) {
  if (values.size() != impl_->series.size())
    throw std::invalid_argument(fmt::format("RunOutput::append_row: {} values for {} series",
                                            values.size(), impl_->series.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    h5::append_row(impl_->file, impl_->series[i], impl_->series_names[i], &values[i]);
}

void RunOutput::write_snapshot(std::uint64_t step, real time, const Grains& g) {
  const h5::File& f = impl_->file;
  const std::size_t n = g.size();
  const std::string name = fmt::format("{:06}", impl_->snapshots.size());
  const std::string group = "/snapshots/" + name;
  const h5::Id handle = h5::create_group(f, group);
  h5::write_attr(f, handle, "time", static_cast<double>(time));
  h5::write_attr(f, handle, "step", step);

  std::vector<real> position(3 * n), velocity(3 * n), diameter(n);
  for (std::size_t i = 0; i < n; ++i) {
    position[3 * i] = g.x[i];
    position[3 * i + 2] = g.z[i];
    velocity[3 * i] = g.vx[i];
    velocity[3 * i + 2] = g.vz[i];
    diameter[i] = g.diameter(i);
  }
  h5::write_dataset(f, group + "/position", {n, 3}, position.data());
  h5::write_dataset(f, group + "/velocity", {n, 3}, velocity.data());
  h5::write_vector<real>(f, group + "/spin", g.omega);
  h5::write_vector<real>(f, group + "/diameter", diameter);
  h5::write_vector<std::uint64_t>(f, group + "/id", g.id);
  h5::write_vector<std::uint8_t>(f, group + "/fixed", g.fixed);
  impl_->snapshots.push_back({name, time, n});

  f.flush();  // the XDMF file only lists snapshots that are on disk
  write_text_atomically(
      impl_->xdmf_path,
      xdmf_document(std::filesystem::path(f.path()).filename().string(), impl_->snapshots));
}

void RunOutput::set_tracks(std::span<const std::uint64_t> ids) {
  if (impl_->resumed && impl_->tracks_declared) {
    if (!std::equal(ids.begin(), ids.end(), impl_->track_ids.begin(), impl_->track_ids.end()))
      impl_->file.fail("/tracks/ids differs from the tracked grains of the resumed run");
    return;
  }
  if (impl_->tracks_declared) throw std::logic_error("RunOutput::set_tracks: called twice");
  const h5::File& f = impl_->file;
  const hsize_t m = ids.size();
  const hsize_t rows = std::clamp<hsize_t>(kTrackChunkValues / std::max<hsize_t>(m, 1), 1, 1024);
  h5::write_vector(f, "/tracks/ids", ids);
  impl_->track_time =
      h5::create_dataset(f, "/tracks/time", H5T_NATIVE_DOUBLE, {0}, kSeriesChunkRows);
  for (std::size_t k = 0; k < kTrackFields.size(); ++k)
    impl_->track_fields[k] = h5::create_dataset(f, std::string("/tracks/") + kTrackFields[k],
                                                H5T_NATIVE_DOUBLE, {0, m}, rows);
  impl_->track_ids.assign(ids.begin(), ids.end());
  impl_->tracks_declared = true;
}

void RunOutput::append_track_sample(real time, const Grains& g,
                                    std::span<const std::size_t> index) {
  if (!impl_->tracks_declared)
    throw std::logic_error("RunOutput::append_track_sample: set_tracks was not called");
  const std::vector<std::uint64_t>& ids = impl_->track_ids;
  if (index.size() != ids.size())
    throw std::invalid_argument(fmt::format(
        "RunOutput::append_track_sample: {} indices for {} tracks", index.size(), ids.size()));
  for (std::size_t k = 0; k < ids.size(); ++k)
    if (index[k] >= g.size() || g.id[index[k]] != ids[k])
      throw std::invalid_argument(fmt::format(
          "RunOutput::append_track_sample: index {} is not grain id {}", index[k], ids[k]));

  const h5::File& f = impl_->file;
  h5::append_row(f, impl_->track_time, "/tracks/time", &time);
  const std::array<const std::vector<real>*, kTrackFields.size()> fields = {&g.x, &g.z, &g.vx,
                                                                            &g.vz, &g.omega};
  std::vector<real> row(ids.size());
  for (std::size_t k = 0; k < fields.size(); ++k) {
    for (std::size_t j = 0; j < ids.size(); ++j) row[j] = (*fields[k])[index[j]];
    h5::append_row(f, impl_->track_fields[k], std::string("/tracks/") + kTrackFields[k],
                   row.data());
  }
}

void RunOutput::write_array(const std::string& name, std::span<const real> values) {
  if (impl_->resumed && h5::exists(impl_->file, name)) {
    const std::vector<real> old = h5::read_vector<real>(impl_->file, name);
    if (old.size() != values.size() ||
        (!old.empty() && std::memcmp(old.data(), values.data(), old.size() * sizeof(real)) != 0))
      impl_->file.fail(fmt::format("{} differs from the one written before the checkpoint ({} values, now {}): "
                                   "the resumed run is not the run that wrote this file",
                                   name, old.size(), values.size()));
    return;
  }
  create_parents(impl_->file, name);
  h5::write_vector<real>(impl_->file, name, values);
  impl_->fixed_names.push_back(name);
}

void RunOutput::append_array_row(const std::string& name, std::span<const real> row) {
  auto it = impl_->tables.find(name);
  if (it == impl_->tables.end()) {
    create_parents(impl_->file, name);
    const hsize_t rows = std::clamp<hsize_t>(kTrackChunkValues / std::max<hsize_t>(row.size(), 1), 1, 1024);
    h5::Id d = h5::create_dataset(impl_->file, name, H5T_NATIVE_DOUBLE, {0, row.size()}, rows);
    it = impl_->tables.emplace(name, Impl::Table{std::move(d), row.size()}).first;
  }
  // A table made here has the caller's width; one of a reopened run.h5 has the file's, which a
  // damaged or foreign file may not match (found by fuzz_runfile_edit).
  if (row.size() != it->second.width || row.empty())
    throw IoError(fmt::format("'{}': {} holds rows of {} values, this run writes {}: the file does not match the "
                              "run's checkpoint", impl_->file.path(), name, it->second.width, row.size()));
  h5::append_row(impl_->file, it->second.dataset, name, row.data());
}

void RunOutput::append_value(const std::string& name, real value) {
  auto it = impl_->tables.find(name);
  if (it == impl_->tables.end()) {
    create_parents(impl_->file, name);
    h5::Id d = h5::create_dataset(impl_->file, name, H5T_NATIVE_DOUBLE, {0}, kSeriesChunkRows);
    it = impl_->tables.emplace(name, Impl::Table{std::move(d), 0}).first;
  }
  if (it->second.width != 0)
    throw std::invalid_argument(fmt::format("RunOutput::append_value: {} is a 2-D dataset", name));
  h5::append_row(impl_->file, it->second.dataset, name, &value);
}

void RunOutput::write_attribute(const std::string& name, real value) {
  const h5::File& f = impl_->file;
  if (impl_->resumed && h5::attr_exists(f, f, name.c_str())) {
    const double old = h5::read_double_attr(f, name.c_str());
    if (std::memcmp(&old, &value, sizeof old) != 0)
      f.fail(fmt::format("attribute {} = {} differs from the {} written before the checkpoint: the resumed run "
                         "is not the run that wrote this file", name, value, old));
    return;
  }
  h5::write_attr(f, f, name.c_str(), static_cast<double>(value));
  impl_->attribute_names.push_back(name);
}

void RunOutput::flush() {
  impl_->file.flush();
}

void RunOutput::sync() {
  impl_->file.sync();
}

namespace {
std::string join_lines(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += n + "\n";
  return s;
}
std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}
constexpr std::array<const char*, 3> kStandardAttributes = {"ripples_version", "git_hash", "units"};
}  // namespace

// /run_output: attrs snapshots; snapshot_time (S), snapshot_grains (S); extendible (names, one a
// line), rows (their row counts, aligned); fixed (names of the write_array datasets); attributes
// (names of the write_attribute attributes).
void RunOutput::save_state(StateOut& state) const {
  const Impl& m = *impl_;
  std::vector<std::string> names;
  std::vector<std::uint64_t> rows;
  auto add = [&](const std::string& name, const h5::Id& d) {
    names.push_back(name);
    rows.push_back(h5::extent(m.file, d, name).at(0));
  };
  for (std::size_t i = 0; i < m.series.size(); ++i) add(m.series_names[i], m.series[i]);
  if (m.tracks_declared) {
    add("/tracks/time", m.track_time);
    for (std::size_t k = 0; k < kTrackFields.size(); ++k)
      add(std::string("/tracks/") + kTrackFields[k], m.track_fields[k]);
  }
  for (const auto& [name, table] : m.tables) add(name, table.dataset);
  std::vector<real> snap_time;
  std::vector<std::uint64_t> snap_grains;
  for (const SnapshotEntry& e : m.snapshots) {
    snap_time.push_back(e.time);
    snap_grains.push_back(e.n);
  }
  state.put("snapshots", static_cast<std::uint64_t>(m.snapshots.size()));
  state.put("snapshot_time", std::span<const real>(snap_time));
  state.put("snapshot_grains", std::span<const std::uint64_t>(snap_grains));
  state.put("extendible", join_lines(names));
  state.put("rows", std::span<const std::uint64_t>(rows));
  state.put("fixed", join_lines(m.fixed_names));
  state.put("attributes", join_lines(m.attribute_names));
}

RunOutput::RunOutput(const std::string& path, const std::string& config_toml, std::vector<std::string> series_names,
                     const StateIn& state) {
  if (series_names.empty() || series_names.front() != "time")
    throw std::invalid_argument("RunOutput: the first time series must be \"time\"");
  const std::uint64_t n_snap = state.get_uint("snapshots");
  const std::vector<real> snap_time = state.get_reals("snapshot_time");
  const std::vector<std::uint64_t> snap_grains = state.get_uints("snapshot_grains");
  const std::vector<std::string> extendible = split_lines(state.get_string("extendible"));
  const std::vector<std::uint64_t> rows = state.get_uints("rows");
  const std::vector<std::string> fixed = split_lines(state.get_string("fixed"));
  const std::vector<std::string> attributes = split_lines(state.get_string("attributes"));
  if (snap_time.size() != n_snap || snap_grains.size() != n_snap)
    state.fail(fmt::format("{} snapshots but {} times and {} grain counts", n_snap, snap_time.size(),
                           snap_grains.size()));
  if (rows.size() != extendible.size())
    state.fail(fmt::format("{} extendible datasets but {} row counts", extendible.size(), rows.size()));

  impl_ = std::make_unique<Impl>(h5::File::open_write(path));
  Impl& m = *impl_;
  const h5::File& f = m.file;
  f.hold_metadata_until_flush();
  m.resumed = true;

  // What the file held at the checkpoint: everything else goes.
  std::set<std::string> keep = {"/config", "/timeseries", "/snapshots", "/tracks"};
  auto keep_with_parents = [&](const std::string& name) {
    keep.insert(name);
    for (std::size_t pos = name.find('/', 1); pos != std::string::npos; pos = name.find('/', pos + 1))
      keep.insert(name.substr(0, pos));
  };
  for (const std::string& n : extendible) keep_with_parents(n);
  for (const std::string& n : fixed) keep_with_parents(n);
  const bool tracks = std::find(extendible.begin(), extendible.end(), "/tracks/time") != extendible.end();
  if (tracks) keep.insert("/tracks/ids");
  std::set<std::string> snapshot_groups;
  for (std::uint64_t k = 0; k < n_snap; ++k) snapshot_groups.insert(fmt::format("/snapshots/{:06}", k));
  std::vector<std::string> doomed;
  for (const std::string& name : h5::list_objects(f)) {
    if (keep.count(name)) continue;
    const std::size_t slash = name.rfind('/');
    const std::string parent = name.substr(0, slash);
    if (snapshot_groups.count(name) || snapshot_groups.count(parent)) continue;
    // A child of an object already doomed goes with it.
    bool under_doomed = false;
    for (const std::string& d : doomed) under_doomed = under_doomed || name.rfind(d + "/", 0) == 0;
    if (!under_doomed) doomed.push_back(name);
  }
  for (const std::string& name : doomed) h5::remove(f, name);
  for (std::uint64_t k = 0; k < n_snap; ++k)
    if (!h5::exists(f, fmt::format("/snapshots/{:06}", k)))
      f.fail(fmt::format("/snapshots/{:06} is missing: the checkpoint lists {} snapshots", k, n_snap));
  for (const std::string& name : h5::attr_names(f, f)) {
    const bool standard = std::find(kStandardAttributes.begin(), kStandardAttributes.end(), name) !=
                          kStandardAttributes.end();
    if (!standard && std::find(attributes.begin(), attributes.end(), name) == attributes.end())
      h5::delete_attr(f, f, name.c_str());
  }
  for (const std::string& name : attributes)
    if (!h5::attr_exists(f, f, name.c_str())) f.fail(fmt::format("attribute {} is missing", name));
  for (const std::string& name : fixed)
    if (!h5::exists(f, name)) f.fail(fmt::format("{} is missing", name));
  m.fixed_names = fixed;
  m.attribute_names = attributes;

  // The extendible datasets, cut back to their rows at the checkpoint.
  std::map<std::string, h5::Id> open;
  for (std::size_t k = 0; k < extendible.size(); ++k) {
    const std::string& name = extendible[k];
    h5::Id d = h5::open_dataset(f, name);
    const std::vector<hsize_t> dims = h5::extent(f, d, name);
    if (dims.empty() || dims[0] < rows[k])
      f.fail(fmt::format("{} has {} rows, fewer than the {} it had at the checkpoint: the file was damaged", name,
                         dims.empty() ? 0 : dims[0], rows[k]));
    h5::set_rows(f, d, name, rows[k]);
    open.emplace(name, std::move(d));
  }
  auto take = [&](const std::string& name) {
    auto it = open.find(name);
    if (it == open.end()) f.fail(fmt::format("{} is not among the extendible datasets of the checkpoint", name));
    h5::Id d = std::move(it->second);
    open.erase(it);
    return d;
  };
  for (const std::string& name : series_names) {
    m.series_names.push_back("/timeseries/" + name);
    m.series.push_back(take(m.series_names.back()));
  }
  if (tracks) {
    m.track_time = take("/tracks/time");
    for (std::size_t k = 0; k < kTrackFields.size(); ++k) m.track_fields[k] = take(std::string("/tracks/") + kTrackFields[k]);
    m.track_ids = h5::read_vector<std::uint64_t>(f, "/tracks/ids");
    m.tracks_declared = true;
  }
  for (auto& [name, d] : open) {
    const std::vector<hsize_t> dims = h5::extent(f, d, name);
    const std::size_t width = dims.size() == 1 ? 0 : static_cast<std::size_t>(dims[1]);
    m.tables.emplace(name, Impl::Table{std::move(d), width});
  }
  for (const std::string& n : m.series_names)
    if (std::find(extendible.begin(), extendible.end(), n) == extendible.end())
      f.fail(fmt::format("time series {} is not in the checkpoint", n));

  if (h5::read_string(f, "/config") != config_toml) {
    h5::remove(f, "/config");
    h5::write_string(f, "/config", config_toml);
  }
  for (std::uint64_t k = 0; k < n_snap; ++k)
    m.snapshots.push_back({fmt::format("{:06}", k), snap_time[k], static_cast<std::size_t>(snap_grains[k])});
  f.sync();
  std::error_code ignored;
  if (m.snapshots.empty())
    std::filesystem::remove(m.xdmf_path, ignored);
  else
    write_text_atomically(m.xdmf_path,
                          xdmf_document(std::filesystem::path(f.path()).filename().string(), m.snapshots));
}

const std::string& RunOutput::path() const {
  return impl_->file.path();
}

std::size_t RunOutput::snapshot_count() const {
  return impl_->snapshots.size();
}

}  // namespace ripples
