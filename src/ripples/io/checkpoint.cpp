#include "ripples/io/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "ripples/io/atomic_file.hpp"
#include "ripples/io/h5.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/io/sealed_file.hpp"
#include "ripples/version.hpp"

namespace ripples {
namespace {

constexpr const char* kFormat = "ripples-checkpoint";
constexpr std::uint64_t kFormatVersion = 1;
constexpr SealedKind kCheckpointKind{"checkpoint",
                                     "it cannot be resumed by this ripples: start the run again with `ripples run`"};

std::string join(const std::string& path, std::string_view key) {
  std::string out = path;
  if (out.empty() || out.back() != '/') out.push_back('/');
  out.append(key);
  return out;
}

// The group at path, opened (the root is the file itself).
h5::Id open_at(const h5::File& f, const std::string& path) {
  if (path != "/") return h5::open_group(f, path);
  return h5::Id(f.check(H5Gopen2(f, "/", H5P_DEFAULT), "cannot open the root group"), H5Gclose);
}

}  // namespace

void fsync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw IoError(fmt::format("'{}': cannot open for fsync: {}", path, std::strerror(errno)));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw IoError(fmt::format("'{}': fsync failed: {}", path, std::strerror(err)));
}

// ---- StateOut

std::string StateOut::child(std::string_view key) const { return join(path_, key); }

void StateOut::put(std::string_view key, real value) {
  if (!file_) return;
  const h5::Id g = open_at(*file_, path_);
  h5::write_attr(*file_, g, std::string(key).c_str(), static_cast<double>(value));
}

void StateOut::put(std::string_view key, std::uint64_t value) {
  if (!file_) return;
  const h5::Id g = open_at(*file_, path_);
  h5::write_attr(*file_, g, std::string(key).c_str(), value);
}

void StateOut::put(std::string_view key, const std::string& text) {
  if (file_) h5::write_string(*file_, child(key), text);
}

void StateOut::put(std::string_view key, std::span<const real> values) {
  if (!file_) return;
  h5::write_vector<real>(*file_, child(key), values);
}

void StateOut::put(std::string_view key, std::span<const std::uint64_t> values) {
  if (!file_) return;
  h5::write_vector<std::uint64_t>(*file_, child(key), values);
}

void StateOut::put(std::string_view key, std::span<const std::uint8_t> values) {
  if (!file_) return;
  h5::write_vector<std::uint8_t>(*file_, child(key), values);
}

void StateOut::put(std::string_view key, const std::vector<std::vector<real>>& lists) {
  StateOut g = group(key);
  std::vector<real> values;
  std::vector<std::uint64_t> counts;
  for (const auto& l : lists) {
    values.insert(values.end(), l.begin(), l.end());
    counts.push_back(l.size());
  }
  g.put("values", std::span<const real>(values));
  g.put("counts", std::span<const std::uint64_t>(counts));
}

StateOut StateOut::group(std::string_view name) const {
  const std::string p = child(name);
  if (file_) h5::create_group(*file_, p);
  return StateOut(file_, p);
}

// ---- StateIn

std::string StateIn::child(std::string_view key) const { return join(path_, key); }

const std::string& StateIn::file_path() const { return file_->path(); }

void StateIn::fail(const std::string& what) const { file_->fail(fmt::format("{}: {}", path_, what)); }

bool StateIn::has(std::string_view key) const {
  if (h5::exists(*file_, child(key))) return true;
  const h5::Id g = open_at(*file_, path_);
  return h5::attr_exists(*file_, g, std::string(key).c_str());
}

real StateIn::get_real(std::string_view key) const {
  const h5::Id g = open_at(*file_, path_);
  return h5::read_double_attr(*file_, g, std::string(key).c_str());
}

std::uint64_t StateIn::get_uint(std::string_view key) const {
  const h5::Id g = open_at(*file_, path_);
  return h5::read_uint_attr(*file_, g, std::string(key).c_str());
}

std::string StateIn::get_string(std::string_view key) const { return h5::read_string(*file_, child(key)); }

std::vector<real> StateIn::get_reals(std::string_view key) const { return h5::read_vector<real>(*file_, child(key)); }

std::vector<std::uint64_t> StateIn::get_uints(std::string_view key) const {
  return h5::read_vector<std::uint64_t>(*file_, child(key));
}

std::vector<std::uint8_t> StateIn::get_bytes(std::string_view key) const {
  return h5::read_vector<std::uint8_t>(*file_, child(key));
}

std::vector<std::vector<real>> StateIn::get_lists(std::string_view key) const {
  const StateIn g = group(key);
  const std::vector<real> values = g.get_reals("values");
  const std::vector<std::uint64_t> counts = g.get_uints("counts");
  std::uint64_t total = 0;
  for (std::uint64_t c : counts) {
    if (c > values.size() - total) g.fail(fmt::format("counts add up to more than the {} values", values.size()));
    total += c;
  }
  if (total != values.size()) g.fail(fmt::format("counts add up to {}, not the {} values", total, values.size()));
  std::vector<std::vector<real>> lists(counts.size());
  std::size_t at = 0;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    lists[k].assign(values.begin() + static_cast<std::ptrdiff_t>(at),
                    values.begin() + static_cast<std::ptrdiff_t>(at + counts[k]));
    at += counts[k];
  }
  return lists;
}

namespace {
template <class T>
void get_checked(const StateIn& s, std::string_view key, std::vector<T>& out, std::size_t expected,
                 std::vector<T> values) {
  if (values.size() != expected)
    s.fail(fmt::format("{} holds {} values, expected {}", key, values.size(), expected));
  out = std::move(values);
}
}  // namespace

void StateIn::get(std::string_view key, std::vector<real>& out, std::size_t expected) const {
  get_checked(*this, key, out, expected, get_reals(key));
}
void StateIn::get(std::string_view key, std::vector<std::uint64_t>& out, std::size_t expected) const {
  get_checked(*this, key, out, expected, get_uints(key));
}
void StateIn::get(std::string_view key, std::vector<std::uint8_t>& out, std::size_t expected) const {
  get_checked(*this, key, out, expected, get_bytes(key));
}

StateIn StateIn::group(std::string_view name) const {
  const std::string p = child(name);
  if (!h5::exists(*file_, p)) fail(fmt::format("missing group {}", name));
  return StateIn(file_, p);
}

// ---- CheckpointWriter

struct CheckpointWriter::Impl {
  explicit Impl(std::string target) : atomic(std::move(target)), file(h5::File::create(atomic.temp_path(), kSealBlockSize)) {}
  AtomicFile atomic;
  h5::File file;
  std::string target;
};

CheckpointWriter::CheckpointWriter(std::string path) {
  impl_ = std::make_unique<Impl>(path);
  impl_->target = std::move(path);
  const h5::File& f = impl_->file;
  h5::write_attr(f, f, "format", std::string(kFormat));
  h5::write_attr(f, f, "format_version", kFormatVersion);
  h5::write_attr(f, f, "ripples_version", std::string(version));
  h5::write_attr(f, f, "git_hash", std::string(git_hash));
}

CheckpointWriter::~CheckpointWriter() = default;

StateOut CheckpointWriter::root() { return StateOut(&impl_->file, "/"); }

void CheckpointWriter::commit() {
  impl_->file.close();
  seal_file(impl_->atomic.temp_path());  // the integrity header, then fsync
  impl_->atomic.commit();
  const std::filesystem::path parent = std::filesystem::path(impl_->target).parent_path();
  fsync_path(parent.empty() ? "." : parent.string());
}

// ---- CheckpointReader

CheckpointReader::CheckpointReader(const std::string& path)
    // Checked whole before HDF5 sees a byte of it: HDF5 crashes on some corrupt files.
    : file_(std::make_unique<h5::File>(h5::File::open_image(path, read_sealed_file(path, kCheckpointKind)))) {
  const h5::File& f = *file_;
  if (!h5::attr_exists(f, f, "format") || h5::read_string_attr(f, "format") != kFormat)
    f.fail(fmt::format("not a ripples checkpoint (no attribute format = \"{}\")", kFormat));
  const std::int64_t v = h5::read_int_attr(f, "format_version");
  if (v != static_cast<std::int64_t>(kFormatVersion))
    f.fail(fmt::format("checkpoint format_version {} is not the {} this ripples reads", v, kFormatVersion));
  written_by_ = fmt::format("{} ({})", h5::read_string_attr(f, "ripples_version"), h5::read_string_attr(f, "git_hash"));
}

CheckpointReader::~CheckpointReader() = default;

StateIn CheckpointReader::root() const { return StateIn(file_.get(), "/"); }

}  // namespace ripples
