// The integrity header of bed files and checkpoints (io/sealed_file.hpp): written by save_bed and
// CheckpointWriter, checked by load_bed and CheckpointReader before HDF5 sees the file. Any flipped
// byte, a truncation, appended bytes or a file without the header is refused with an IoError that
// names the file and what is wrong, and HDF5 prints nothing and keeps nothing open.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "ripples/io/checkpoint.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/io/sealed_file.hpp"

namespace ripples {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  ASSERT_TRUE(out.good());
}

std::uint64_t le64(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(b[at + k]) << (8 * k);
  return v;
}

Grains some_grains() {
  Grains g;
  for (int i = 0; i < 40; ++i)
    g.add(1.0 + 0.01 * i, 0.5 * i, 1.0 + (i % 5), 0.1 * i, -0.2, 0.3, i < 4);
  return g;
}

ContactSprings some_springs() {
  ContactSprings s;
  s.id_a = {0, 1, 2};
  s.id_b = {1, 2, 3};
  s.spring = {1e-3, -2e-3, 3e-3};
  s.wall_id = {0};
  s.wall_spring = {4e-4};
  return s;
}

// The two sealed kinds, each written by ripples and read back by its reader.
struct Kind {
  const char* name;
  std::function<void(const std::string&)> write;
  std::function<void(const std::string&)> read;
  const char* regenerate;  // a part of the message for an unsealed HDF5 file
};

const Kind kBed{"bed",
                [](const std::string& p) {
                  save_bed(p, some_grains(), {20, 30, "rough"}, some_springs());
                },
                [](const std::string& p) {
                  BedFileInfo info;
                  ContactSprings s;
                  load_bed(p, &info, &s);
                },
                "write it again with `ripples bed CONFIG -o FILE`"};

const Kind kCheckpoint{"checkpoint",
                       [](const std::string& p) {
                         CheckpointWriter w(p);
                         StateOut root = w.root();
                         root.put("time", real{1.25});
                         root.put("step", std::uint64_t{7});
                         root.put("config", std::string("[time]\nduration = 2\n"));
                         StateOut sim = root.group("simulation");
                         const std::vector<real> x = some_grains().x;
                         sim.put("x", std::span<const real>(x));
                         sim.put("lists", std::vector<std::vector<real>>{{1, 2}, {}, {3}});
                         w.commit();
                       },
                       [](const std::string& p) {
                         const CheckpointReader r(p);
                         const StateIn root = r.root();
                         (void)root.get_real("time");
                         (void)root.get_string("config");
                         (void)root.group("simulation").get_reals("x");
                       },
                       "start the run again with `ripples run`"};

class SealedFile : public ::testing::TestWithParam<const Kind*> {
 protected:
  SealedFile()
      : dir_(fs::path(::testing::TempDir()) /
             fmt::format("ripples_sealed_{}_{}", ::getpid(),
                         ::testing::UnitTest::GetInstance()->current_test_info()->name())) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~SealedFile() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  const Kind& kind() const { return *GetParam(); }

  // The reader refuses path with a message naming it and holding `problem`, and HDF5 printed
  // nothing and kept nothing open.
  void expect_refused(const std::string& path, const std::string& problem) const {
    ::testing::internal::CaptureStderr();
    try {
      kind().read(path);
      ADD_FAILURE() << "read " << path << ", expected: " << problem;
    } catch (const IoError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("'" + path + "': "), std::string::npos) << what;
      EXPECT_NE(what.find(problem), std::string::npos) << what;
    }
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "something printed to stderr";
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0) << "HDF5 objects left open";
  }

  fs::path dir_;
};

TEST(Sha256, KnownVectors) {  // FIPS 180-2 examples
  const auto hex = [](const std::array<std::uint8_t, 32>& d) {
    std::string s;
    for (std::uint8_t b : d) s += fmt::format("{:02x}", b);
    return s;
  };
  EXPECT_EQ(hex(sha256(reinterpret_cast<const std::uint8_t*>("abc"), 3)),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(hex(sha256(nullptr, 0)),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST_P(SealedFile, RoundTripAndHeaderLayout) {
  const std::string path = file("f.h5");
  kind().write(path);
  EXPECT_NO_THROW(kind().read(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const std::vector<std::uint8_t> b = bytes_of(path);
  ASSERT_GT(b.size(), kSealBlockSize);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 16), std::string("RIPPLES-SEALED\n\0", 16));
  EXPECT_EQ(le64(b, 16), 1u);
  EXPECT_EQ(le64(b, 24), b.size());
  const auto digest = sha256(b.data() + kSealBlockSize, b.size() - kSealBlockSize);
  EXPECT_TRUE(std::equal(digest.begin(), digest.end(), b.begin() + 32));
  EXPECT_TRUE(std::all_of(b.begin() + 64, b.begin() + kSealBlockSize,
                          [](std::uint8_t c) { return c == 0; }));
  // HDF5 finds its superblock after the block: a plain HDF5 open (h5py, h5dump) reads the file.
  EXPECT_EQ(std::string(b.begin() + kSealBlockSize, b.begin() + kSealBlockSize + 4), "\x89HDF");
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Fclose(f);
  // Written again over itself: still sealed, and the same size.
  kind().write(path);
  EXPECT_NO_THROW(kind().read(path));
  EXPECT_EQ(bytes_of(path).size(), b.size());
}

TEST_P(SealedFile, AFlippedByteAnywhereIsRefused) {
  const std::string path = file("f.h5");
  kind().write(path);
  const std::vector<std::uint8_t> good = bytes_of(path);
  const std::size_t n = good.size(), u = kSealBlockSize;
  const struct {
    std::size_t at;
    const char* problem;
  } cases[] = {
      {0, "no ripples header"},
      {15, "no ripples header"},  // magic
      {16, "ripples header version"},
      {23, "ripples header version"},
      {24, nullptr},  // the length (bytes 24-31, little endian): the message follows from the new length
      {26, nullptr},
      {31, nullptr},
      {32, "checksum mismatch"},  // the digest
      {63, "checksum mismatch"},
      {64, "reserved"},  // the reserved zeros
      {511, "reserved"},
      {u, "checksum mismatch"},  // HDF5's signature
      {u + 8, "checksum mismatch"},
      {u + 9, "checksum mismatch"},  // superblock versions
      {u + 24, "checksum mismatch"},
      {u + 40, "checksum mismatch"},  // superblock addresses
      {u + 60, "checksum mismatch"},
      {n / 2, "checksum mismatch"},
      {n - 1, "checksum mismatch"},
  };
  for (const auto& c : cases)
    for (std::uint8_t mask : {std::uint8_t{0x01}, std::uint8_t{0x80}, std::uint8_t{0xff}}) {
      SCOPED_TRACE(fmt::format("byte {} of {} xor {:#x}", c.at, n, mask));
      std::vector<std::uint8_t> b = good;
      b[c.at] ^= mask;
      write_bytes(path, b);
      if (c.problem) {
        expect_refused(path, c.problem);
        continue;
      }
      std::uint64_t length = 0;
      for (int k = 7; k >= 0; --k) length = (length << 8) | b[24 + static_cast<std::size_t>(k)];
      expect_refused(path, length <= u   ? "no more than the header itself"
                           : length > n ? fmt::format("is truncated: {} of {} bytes", n, length)
                                        : fmt::format("is corrupt: {} bytes, but its ripples header says {}", n, length));
    }
}

TEST_P(SealedFile, TruncatedOrLengthenedIsRefused) {
  const std::string path = file("f.h5");
  kind().write(path);
  const std::vector<std::uint8_t> good = bytes_of(path);
  const std::size_t n = good.size();
  for (std::size_t keep : {std::size_t{1}, std::size_t{16}, std::size_t{100}, std::size_t{511},
                           std::size_t{512}, std::size_t{513}, std::size_t{608}, n / 2, n - 1}) {
    SCOPED_TRACE(keep);
    write_bytes(path, std::vector<std::uint8_t>(good.begin(),
                                                good.begin() + static_cast<std::ptrdiff_t>(keep)));
    expect_refused(path, keep < 64 ? fmt::format("is truncated: {} of at least 512 bytes", keep)
                                   : fmt::format("is truncated: {} of {} bytes", keep, n));
  }
  write_bytes(path, {});
  expect_refused(path, "is empty (0 bytes)");
  std::vector<std::uint8_t> longer = good;
  longer.push_back(0);
  write_bytes(path, longer);
  expect_refused(path,
                 fmt::format("is corrupt: {} bytes, but its ripples header says {}", n + 1, n));
  // The header's length rewritten to match a truncated file: the digest refuses it.
  std::vector<std::uint8_t> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n - 100));
  for (int k = 0; k < 8; ++k) cut[24 + k] = static_cast<std::uint8_t>((n - 100) >> (8 * k));
  write_bytes(path, cut);
  expect_refused(path, "checksum mismatch");
  std::vector<std::uint8_t> tiny = good;
  for (int k = 0; k < 8; ++k) tiny[24 + k] = k == 0 ? 100 : 0;
  write_bytes(path, tiny);
  expect_refused(path, "gives a length of 100 bytes");
}

TEST_P(SealedFile, FilesNotWrittenByRipplesAreRefused) {
  const std::string hint = kind().regenerate;
  {  // An HDF5 file without a user block: what ripples wrote before its files were sealed.
    const hid_t f = H5Fcreate(file("plain.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    H5Fclose(f);
  }
  expect_refused(file("plain.h5"), "was not written by ripples (no ripples header): an HDF5 file");
  expect_refused(file("plain.h5"), hint);
  {  // With an empty user block: HDF5's signature is at 512.
    const hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
    H5Pset_userblock(fcpl, 1024);
    const hid_t f = H5Fcreate(file("block.h5").c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    H5Fclose(f);
    H5Pclose(fcpl);
  }
  expect_refused(file("block.h5"), "no ripples header): an HDF5 file");
  {  // The run file: HDF5, not sealed.
    RunOutput out(file("run.h5"), "", {"time"});
  }
  expect_refused(file("run.h5"), "no ripples header): an HDF5 file");
  std::ofstream(file("text.h5")) << "x, z\n1, 2\n";
  expect_refused(file("text.h5"), "no ripples header): not a ripples");
  expect_refused(file("text.h5"), "and not an HDF5 file");
  expect_refused(file("missing.h5"), "no such file");
  fs::create_directories(file("folder.h5"));
  expect_refused(file("folder.h5"), "is not a regular file");
  ASSERT_EQ(::mkfifo(file("fifo.h5").c_str(), 0600), 0);
  expect_refused(file("fifo.h5"),
                 "is not a regular file");  // refused at once, not waiting for a writer
}

TEST_P(SealedFile, TheOtherKindIsRefusedByItsFormat) {
  const std::string path = file("f.h5");
  const Kind& other = &kind() == &kBed ? kCheckpoint : kBed;
  other.write(path);
  expect_refused(path, &kind() == &kBed ? "format 'ripples-checkpoint' is not 'ripples-bed'"
                                        : "not a ripples checkpoint");
}

// seal_file never writes over a file without an empty user block (that would be HDF5's superblock).
TEST(SealFile, RefusesAFileWithoutAnEmptyUserBlock) {
  const std::string path = ::testing::TempDir() + fmt::format("/ripples_seal_{}.h5", ::getpid());
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Fclose(f);
  const std::vector<std::uint8_t> before = bytes_of(path);
  EXPECT_THROW(seal_file(path), IoError);
  EXPECT_EQ(bytes_of(path), before);
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Io, SealedFile, ::testing::Values(&kBed, &kCheckpoint),
                         [](const auto& info) { return std::string(info.param->name); });

}  // namespace
}  // namespace ripples
