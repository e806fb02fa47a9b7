// save_bed and load_bed (layout in run_output.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "ripples/io/atomic_file.hpp"
#include "ripples/io/h5.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/io/sealed_file.hpp"

namespace ripples {
namespace {

constexpr const char* kFormat = "ripples-bed";
constexpr std::uint64_t kFormatVersion = 1;
constexpr SealedKind kBedKind{"bed file", "write it again with `ripples bed CONFIG -o FILE`"};

bool valid_floor(const std::string& floor) {
  return floor == "rough" || floor == "flat";
}

}  // namespace

void save_bed(const std::string& path, const Grains& g, const BedFileInfo& info,
              const ContactSprings& springs) {
  if (!valid_floor(info.floor))
    throw std::invalid_argument(
        fmt::format("save_bed: floor '{}' is not rough or flat", info.floor));
  std::vector<real> diameter(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) diameter[i] = g.diameter(i);

  AtomicFile out(path);
  h5::File f = h5::File::create(out.temp_path(), kSealBlockSize);
  h5::write_attr(f, f, "format", std::string(kFormat));
  h5::write_attr(f, f, "format_version", kFormatVersion);
  h5::write_attr(f, f, "lx", static_cast<double>(info.lx));
  h5::write_attr(f, f, "height", static_cast<double>(info.height));
  h5::write_attr(f, f, "floor", info.floor);
  h5::create_group(f, "/grains");
  h5::write_vector<real>(f, "/grains/x", g.x);
  h5::write_vector<real>(f, "/grains/z", g.z);
  h5::write_vector<real>(f, "/grains/vx", g.vx);
  h5::write_vector<real>(f, "/grains/vz", g.vz);
  h5::write_vector<real>(f, "/grains/omega", g.omega);
  h5::write_vector<real>(f, "/grains/diameter", diameter);
  h5::write_vector<std::uint8_t>(f, "/grains/fixed", g.fixed);
  h5::write_vector<std::uint64_t>(f, "/grains/id", g.id);
  h5::create_group(f, "/contacts");
  h5::write_vector<std::uint64_t>(f, "/contacts/id_a", springs.id_a);
  h5::write_vector<std::uint64_t>(f, "/contacts/id_b", springs.id_b);
  h5::write_vector<real>(f, "/contacts/spring", springs.spring);
  h5::write_vector<std::uint64_t>(f, "/contacts/wall_id", springs.wall_id);
  h5::write_vector<real>(f, "/contacts/wall_spring", springs.wall_spring);
  f.close();
  seal_file(out.temp_path());  // and fsync
  out.commit();
}

namespace {

// /contacts: equal lengths, finite springs, ids of grains that exist.
ContactSprings read_springs(const h5::File& f, const std::vector<std::uint64_t>& sorted_ids) {
  ContactSprings s;
  if (!h5::exists(f, "/contacts")) return s;
  s.id_a = h5::read_vector<std::uint64_t>(f, "/contacts/id_a");
  s.id_b = h5::read_vector<std::uint64_t>(f, "/contacts/id_b");
  s.spring = h5::read_vector<real>(f, "/contacts/spring");
  s.wall_id = h5::read_vector<std::uint64_t>(f, "/contacts/wall_id");
  s.wall_spring = h5::read_vector<real>(f, "/contacts/wall_spring");
  if (s.id_a.size() != s.spring.size() || s.id_b.size() != s.spring.size())
    f.fail("/contacts/id_a, id_b and spring differ in length");
  if (s.wall_id.size() != s.wall_spring.size())
    f.fail("/contacts/wall_id and wall_spring differ in length");
  auto known = [&](std::uint64_t id) { return std::binary_search(sorted_ids.begin(), sorted_ids.end(), id); };
  for (std::size_t k = 0; k < s.spring.size(); ++k) {
    if (!std::isfinite(s.spring[k])) f.fail(fmt::format("/contacts/spring[{}] is not finite", k));
    if (!known(s.id_a[k]) || !known(s.id_b[k]))
      f.fail(fmt::format("/contacts entry {} names grain ids {} and {}, not both in /grains/id", k,
                         s.id_a[k], s.id_b[k]));
  }
  for (std::size_t k = 0; k < s.wall_spring.size(); ++k) {
    if (!std::isfinite(s.wall_spring[k])) f.fail(fmt::format("/contacts/wall_spring[{}] is not finite", k));
    if (!known(s.wall_id[k])) f.fail(fmt::format("/contacts/wall_id[{}] = {} is not in /grains/id", k, s.wall_id[k]));
  }
  return s;
}

}  // namespace

Grains load_bed(const std::string& path, BedFileInfo* info, ContactSprings* springs) {
  // Checked whole before HDF5 sees a byte of it: HDF5 crashes on some corrupt files.
  const h5::File f = h5::File::open_image(path, read_sealed_file(path, kBedKind));
  const std::string format = h5::read_string_attr(f, "format");
  if (format != kFormat) f.fail(fmt::format("format '{}' is not '{}'", format, kFormat));
  const std::int64_t version = h5::read_int_attr(f, "format_version");
  if (version != static_cast<std::int64_t>(kFormatVersion))
    f.fail(
        fmt::format("format_version {} is not supported (expected {})", version, kFormatVersion));
  BedFileInfo read_info{h5::read_double_attr(f, "lx"), h5::read_double_attr(f, "height"),
                        h5::read_string_attr(f, "floor")};
  if (!(std::isfinite(read_info.lx) && read_info.lx > 0 && std::isfinite(read_info.height) &&
        read_info.height > 0))
    f.fail("lx and height must be positive and finite");
  if (!valid_floor(read_info.floor))
    f.fail(fmt::format("floor '{}' is not rough or flat", read_info.floor));

  // x, z, vx, vz, omega, diameter: float, finite; diameter positive.
  std::array<std::pair<const char*, std::vector<real>>, 6> reals = {
      {{"x", {}}, {"z", {}}, {"vx", {}}, {"vz", {}}, {"omega", {}}, {"diameter", {}}}};
  for (auto& [name, values] : reals)
    values = h5::read_vector<real>(f, std::string("/grains/") + name);
  const auto fixed = h5::read_vector<std::uint8_t>(f, "/grains/fixed");
  const auto id = h5::read_vector<std::uint64_t>(f, "/grains/id");

  const std::size_t n = reals[0].second.size();
  auto check_length = [&](const char* name, std::size_t size) {
    if (size != n)
      f.fail(fmt::format("/grains/{} has {} entries but /grains/x has {}", name, size, n));
  };
  for (const auto& [name, values] : reals) {
    check_length(name, values.size());
    const auto bad =
        std::find_if(values.begin(), values.end(), [](real v) { return !std::isfinite(v); });
    if (bad != values.end())
      f.fail(fmt::format("/grains/{}[{}] is not finite", name, bad - values.begin()));
  }
  check_length("fixed", fixed.size());
  check_length("id", id.size());
  const auto& [x, z, vx, vz, omega, diameter] =
      std::tie(reals[0].second, reals[1].second, reals[2].second, reals[3].second, reals[4].second,
               reals[5].second);
  for (std::size_t i = 0; i < n; ++i) {
    if (diameter[i] <= 0) f.fail(fmt::format("/grains/diameter[{}] is not positive", i));
    if (fixed[i] > 1) f.fail(fmt::format("/grains/fixed[{}] is neither 0 nor 1", i));
    // Inside the file's own box (a run keeps every grain there): the neighbour grid indexes by them.
    if (!(x[i] >= 0 && x[i] < read_info.lx))
      f.fail(fmt::format("/grains/x[{}] = {} is outside [0, lx = {})", i, x[i], read_info.lx));
    if (!(z[i] >= 0 && z[i] <= read_info.height))
      f.fail(fmt::format("/grains/z[{}] = {} is outside [0, height = {}]", i, z[i], read_info.height));
  }
  std::vector<std::uint64_t> sorted = id;
  std::sort(sorted.begin(), sorted.end());
  if (const auto dup = std::adjacent_find(sorted.begin(), sorted.end()); dup != sorted.end())
    f.fail(fmt::format("grain id {} appears twice", *dup));

  Grains g;
  g.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    g.add(diameter[i], x[i], z[i], vx[i], vz[i], omega[i], fixed[i] != 0);  // zeroes v if fixed
    g.id[i] = id[i];
  }
  if (springs) *springs = read_springs(f, sorted);
  if (info) *info = std::move(read_info);
  return g;
}

}  // namespace ripples
