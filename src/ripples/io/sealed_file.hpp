// Sealed HDF5 files: the integrity header of the bed files and checkpoints that ripples writes and
// later reads back as input (docs/reliability.md). Private to ripples_io (and its tests).
//
// HDF5 1.10.8 crashes or loops forever on some corrupt files, so no byte of a bed or checkpoint
// reaches HDF5's parser before the whole file has been checked. Such a file is created with an
// HDF5 user block of kSealBlockSize bytes (h5::File::create(path, kSealBlockSize)), which HDF5,
// h5py and ParaView skip; once HDF5 has closed the file, seal_file writes into that block:
//
//   offset  size  field
//        0    16  magic "RIPPLES-SEALED\n\0" (ASCII)
//       16     8  version of this header, uint64 little-endian: 1
//       24     8  length of the whole file in bytes, header included, uint64 little-endian
//       32    32  SHA-256 of every byte after the block, [kSealBlockSize, length)
//       64   448  zero
//
// read_sealed_file reads the whole file, checks the magic, version, length, the zero bytes and
// the digest, and returns the bytes; HDF5 then opens those bytes in memory (h5::File::open_image),
// never the file again, so that what it parses is what was checked.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ripples {

inline constexpr std::size_t kSealBlockSize = 512;  // HDF5: a power of two, at least 512
inline constexpr std::string_view kSealMagic{"RIPPLES-SEALED\n\0", 16};
inline constexpr std::uint64_t kSealVersion = 1;

// What a sealed file is, for the messages: "bed file", and how to make a new one of an old file.
struct SealedKind {
  const char* name;        // "bed file", "checkpoint"
  const char* regenerate;  // "write it again with `ripples bed CONFIG -o FILE`"
};

// The SHA-256 of bytes.
std::array<std::uint8_t, 32> sha256(const std::uint8_t* data, std::size_t size);

// The header of a file of `length` bytes whose bytes after the block have the digest `digest`.
std::array<std::uint8_t, kSealBlockSize> seal_header(std::uint64_t length,
                                                     const std::array<std::uint8_t, 32>& digest);

// Writes the header into the first kSealBlockSize bytes of the closed HDF5 file at path (created
// with that user block), then fsyncs the file. Throws IoError naming the file.
void seal_file(const std::string& path);

// The whole file, checked; throws IoError "'<path>': <what is wrong>" for a missing, unreadable,
// truncated, corrupt or unsealed file (an HDF5 file without the header: kind.regenerate).
std::vector<std::uint8_t> read_sealed_file(const std::string& path, const SealedKind& kind);

}  // namespace ripples
