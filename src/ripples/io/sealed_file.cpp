// The integrity header of sealed HDF5 files (layout in sealed_file.hpp).
#include "ripples/io/sealed_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <openssl/evp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <utility>

#include "ripples/io/run_output.hpp"

namespace ripples {
namespace {

constexpr std::size_t kDigestAt = 32, kReservedAt = 64;
constexpr unsigned char kHdf5Signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw IoError(fmt::format("'{}': {}", path, what));
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  int release_and_close() { return ::close(std::exchange(fd_, -1)); }

 private:
  int fd_;
};

// Reads up to size bytes at offset; returns how many there were (fewer only at the end of file).
std::size_t read_at(const std::string& path, int fd, std::uint8_t* out, std::size_t size,
                    std::uint64_t offset) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t r = ::pread(fd, out + done, size - done, static_cast<off_t>(offset + done));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) fail(path, fmt::format("cannot read: {}", std::strerror(errno)));
    if (r == 0) break;
    done += static_cast<std::size_t>(r);
  }
  return done;
}

void put_le64(std::uint8_t* at, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) at[k] = static_cast<std::uint8_t>(v >> (8 * k));
}

std::uint64_t get_le64(const std::uint8_t* at) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(at[k]) << (8 * k);
  return v;
}

// HDF5's signature at 0 or at a power of two from 512 on, where HDF5 looks for it (the first MiB).
bool is_hdf5(const std::string& path, int fd, std::uint64_t size) {
  for (std::uint64_t at = 0; at + sizeof kHdf5Signature <= size && at <= (1u << 20);
       at = at == 0 ? 512 : 2 * at) {
    std::uint8_t sig[sizeof kHdf5Signature];
    if (read_at(path, fd, sig, sizeof sig, at) == sizeof sig &&
        std::memcmp(sig, kHdf5Signature, sizeof sig) == 0)
      return true;
  }
  return false;
}

using DigestContext = std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)>;

DigestContext new_sha256(const std::string& path) {
  DigestContext ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
    fail(path, "cannot compute SHA-256 (OpenSSL)");
  return ctx;
}

std::array<std::uint8_t, 32> finish_sha256(const std::string& path, EVP_MD_CTX* ctx) {
  std::array<std::uint8_t, 32> digest{};
  unsigned int n = 0;
  if (EVP_DigestFinal_ex(ctx, digest.data(), &n) != 1 || n != digest.size())
    fail(path, "cannot compute SHA-256 (OpenSSL)");
  return digest;
}

}  // namespace

std::array<std::uint8_t, 32> sha256(const std::uint8_t* data, std::size_t size) {
  std::array<std::uint8_t, 32> digest{};
  unsigned int n = 0;
  const void* in = size > 0 ? data : digest.data();  // OpenSSL wants a pointer even for 0 bytes
  const bool ok = EVP_Digest(in, size, digest.data(), &n, EVP_sha256(), nullptr) == 1;
  if (!ok || n != digest.size()) throw IoError("cannot compute SHA-256 (OpenSSL)");
  return digest;
}

std::array<std::uint8_t, kSealBlockSize> seal_header(std::uint64_t length,
                                                     const std::array<std::uint8_t, 32>& digest) {
  std::array<std::uint8_t, kSealBlockSize> h{};
  std::copy(kSealMagic.begin(), kSealMagic.end(), h.begin());
  put_le64(h.data() + 16, kSealVersion);
  put_le64(h.data() + 24, length);
  std::copy(digest.begin(), digest.end(), h.begin() + kDigestAt);
  return h;
}

void seal_file(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDWR | O_CLOEXEC));
  if (fd.get() < 0) fail(path, fmt::format("cannot open to seal: {}", std::strerror(errno)));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) fail(path, fmt::format("cannot seal: {}", std::strerror(errno)));
  const auto size = static_cast<std::uint64_t>(st.st_size);
  std::array<std::uint8_t, kSealBlockSize> block{};
  // HDF5 leaves its user block alone: anything but zeros there means the file was created
  // without one, and the header would overwrite HDF5's superblock.
  if (size <= kSealBlockSize ||
      read_at(path, fd.get(), block.data(), block.size(), 0) != block.size() ||
      std::any_of(block.begin(), block.end(), [](std::uint8_t b) { return b != 0; }))
    fail(path, fmt::format("cannot seal: not an HDF5 file with an empty {}-byte user block",
                           kSealBlockSize));
  const DigestContext ctx = new_sha256(path);
  std::vector<std::uint8_t> buf(std::size_t{1} << 20);
  for (std::uint64_t at = kSealBlockSize; at < size;) {
    const std::size_t n =
        read_at(path, fd.get(), buf.data(),
                static_cast<std::size_t>(std::min<std::uint64_t>(buf.size(), size - at)), at);
    if (n == 0) fail(path, "cannot seal: the file shrank while being read");
    if (EVP_DigestUpdate(ctx.get(), buf.data(), n) != 1)
      fail(path, "cannot compute SHA-256 (OpenSSL)");
    at += n;
  }
  const auto header = seal_header(size, finish_sha256(path, ctx.get()));
  for (std::size_t done = 0; done < header.size();) {
    const ssize_t w =
        ::pwrite(fd.get(), header.data() + done, header.size() - done, static_cast<off_t>(done));
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0)
      fail(path, fmt::format("cannot write its ripples header: {}", std::strerror(errno)));
    done += static_cast<std::size_t>(w);
  }
  if (::fsync(fd.get()) != 0) fail(path, fmt::format("fsync failed: {}", std::strerror(errno)));
  if (fd.release_and_close() != 0)
    fail(path, fmt::format("cannot close: {}", std::strerror(errno)));
}

std::vector<std::uint8_t> read_sealed_file(const std::string& path, const SealedKind& kind) {
  // O_NONBLOCK: a FIFO is refused below instead of waiting for a writer.
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.get() < 0) {
    if (errno == ENOENT) fail(path, "no such file");
    fail(path, fmt::format("cannot open: {}", std::strerror(errno)));
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) fail(path, fmt::format("cannot read: {}", std::strerror(errno)));
  if (!S_ISREG(st.st_mode))
    fail(path, fmt::format("is not a regular file, not a ripples {}", kind.name));
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size == 0) fail(path, fmt::format("is empty (0 bytes), not a ripples {}", kind.name));

  std::array<std::uint8_t, kSealBlockSize> head{};
  const std::size_t got = read_at(path, fd.get(), head.data(), head.size(), 0);
  const std::size_t magic_part = std::min(got, kSealMagic.size());
  if (got == 0 || std::memcmp(head.data(), kSealMagic.data(), magic_part) != 0) {
    if (is_hdf5(path, fd.get(), size))
      fail(
          path,
          fmt::format(
              "was not written by ripples (no ripples header): an HDF5 file without the integrity "
              "header that ripples puts in front of every {}; if it is one of an older ripples, {}",
              kind.name, kind.regenerate));
    fail(path, fmt::format("was not written by ripples (no ripples header): not a ripples {}, and "
                           "not an HDF5 file",
                           kind.name));
  }
  if (got < kReservedAt)
    fail(path, fmt::format("is truncated: {} of at least {} bytes", size, kSealBlockSize));
  if (const std::uint64_t v = get_le64(head.data() + 16); v != kSealVersion)
    fail(path, fmt::format("is corrupt, or from a newer ripples: ripples header version {} (this "
                           "ripples reads {})",
                           v, kSealVersion));
  const std::uint64_t length = get_le64(head.data() + 24);
  if (length <= kSealBlockSize)
    fail(path, fmt::format("is corrupt: its ripples header gives a length of {} bytes, no more "
                           "than the header itself",
                           length));
  if (size < length) fail(path, fmt::format("is truncated: {} of {} bytes", size, length));
  if (size > length)
    fail(path,
         fmt::format(
             "is corrupt: {} bytes, but its ripples header says {} (bytes were appended, or the "
             "header is damaged)",
             size, length));
  if (const auto bad = std::find_if(head.begin() + kReservedAt, head.end(),
                                    [](std::uint8_t b) { return b != 0; });
      bad != head.end())
    fail(path, fmt::format("is corrupt: byte {} of its ripples header, reserved, is not zero",
                           bad - head.begin()));

  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(length));
  std::copy(head.begin(), head.end(), bytes.begin());
  const std::size_t rest = bytes.size() - kSealBlockSize;
  if (const std::size_t n =
          read_at(path, fd.get(), bytes.data() + kSealBlockSize, rest, kSealBlockSize);
      n != rest)
    fail(path, fmt::format("is truncated: {} of {} bytes (it shrank while being read)",
                           kSealBlockSize + n, length));
  const auto digest = sha256(bytes.data() + kSealBlockSize, rest);
  // Compared byte by byte into one accumulator, not with memcmp (which std::equal becomes): a
  // coverage-guided fuzzer intercepts memcmp, reads the digest it was compared with and writes it
  // into its next input, so it forges seals and feeds HDF5 the corrupt files the seal exists to
  // keep from it (fuzz.bed hung in HDF5's global heap on such a file, 2026-12-19). The seal guards
  // against damage, not against a forger: a file crafted with a valid digest still reaches HDF5.
  std::uint8_t differ = 0;
  for (std::size_t i = 0; i < digest.size(); ++i) differ |= digest[i] ^ head[kDigestAt + i];
  if (differ != 0)
    fail(path, fmt::format("is corrupt: checksum mismatch (the SHA-256 of its bytes {} to {} is "
                           "not the one in its "
                           "ripples header)",
                           kSealBlockSize, length));
  return bytes;
}

}  // namespace ripples
