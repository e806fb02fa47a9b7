// Checkpoint files: the state of a run, written atomically, read back bit for bit (docs/restart.md).
//
// A checkpoint is an HDF5 file of groups, one per part of the run that has state (the simulation,
// the wind, the run file's row counts, the driver's triggers, each recorder). A part writes its
// state into a StateOut and reads it back from a StateIn; it never sees HDF5 itself:
//
//   void MyRecorder::save_state(StateOut& s) const {
//     s.put("samples", samples_);             // std::uint64_t: an attribute of the group
//     s.put("sums", std::span<const real>(sums_));  // a 1-D dataset, bit for bit
//   }
//   void MyRecorder::load_state(const StateIn& s) {
//     samples_ = s.get_uint("samples");
//     s.get("sums", sums_, sums_.size());     // refuses another length than the one constructed
//   }
//
// Scalars are attributes of the part's group, arrays are datasets in it, sub-groups are nested.
// Every read names the file, the object and what is wrong (IoError) for a missing or malformed one.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ripples/core/real.hpp"

namespace ripples {

namespace h5 {
class File;
}

// One group of a checkpoint being written.
class StateOut {
 public:
  void put(std::string_view key, real value);
  void put(std::string_view key, std::uint64_t value);
  void put(std::string_view key, const std::string& text);
  void put(std::string_view key, std::span<const real> values);
  void put(std::string_view key, std::span<const std::uint64_t> values);
  void put(std::string_view key, std::span<const std::uint8_t> values);
  // A list of lists of numbers (per-thread logs, say): /key/values (all, concatenated) and
  // /key/counts (the length of each list).
  void put(std::string_view key, const std::vector<std::vector<real>>& lists);
  StateOut group(std::string_view name) const;  // created here
  const std::string& path() const { return path_; }
  // A StateOut that writes nothing (its groups neither): for the ranks other than the one that
  // writes a checkpoint, which take part in its collectives but hold no file.
  static StateOut discard() { return StateOut(nullptr, "/"); }
  bool discards() const { return file_ == nullptr; }

 private:
  friend class CheckpointWriter;
  StateOut(const h5::File* file, std::string path) : file_(file), path_(std::move(path)) {}
  std::string child(std::string_view key) const;
  const h5::File* file_;
  std::string path_;  // "/" or "/simulation/wind"
};

// One group of a checkpoint being read.
class StateIn {
 public:
  real get_real(std::string_view key) const;
  std::uint64_t get_uint(std::string_view key) const;
  std::string get_string(std::string_view key) const;
  std::vector<real> get_reals(std::string_view key) const;
  std::vector<std::uint64_t> get_uints(std::string_view key) const;
  std::vector<std::uint8_t> get_bytes(std::string_view key) const;
  std::vector<std::vector<real>> get_lists(std::string_view key) const;
  // Into out, refusing a length other than `expected`.
  void get(std::string_view key, std::vector<real>& out, std::size_t expected) const;
  void get(std::string_view key, std::vector<std::uint64_t>& out, std::size_t expected) const;
  void get(std::string_view key, std::vector<std::uint8_t>& out, std::size_t expected) const;
  bool has(std::string_view key) const;  // an attribute, a dataset or a group of that name
  StateIn group(std::string_view name) const;  // refuses a missing one
  const std::string& path() const { return path_; }
  const std::string& file_path() const;
  // Throws IoError "'<file>': <group path>: <what>".
  [[noreturn]] void fail(const std::string& what) const;

 private:
  friend class CheckpointReader;
  StateIn(const h5::File* file, std::string path) : file_(file), path_(std::move(path)) {}
  std::string child(std::string_view key) const;
  const h5::File* file_;
  std::string path_;
};

// Writes <path>.tmp; commit() closes it, seals it (its length and SHA-256 in the HDF5 user block:
// sealed_file.hpp), fsyncs it, renames it over <path> and fsyncs the folder, so that <path> is
// always either the previous complete checkpoint or the new complete one.
// Destroyed without commit(), the temporary file is removed and <path> is left as it was.
class CheckpointWriter {
 public:
  explicit CheckpointWriter(std::string path);
  ~CheckpointWriter();
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;
  StateOut root();
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Opens a checkpoint; refuses a file that is not a ripples checkpoint of a known format version,
// and, before HDF5 reads any of it, one that is truncated, corrupt or unsealed (IoError).
class CheckpointReader {
 public:
  explicit CheckpointReader(const std::string& path);
  ~CheckpointReader();
  CheckpointReader(const CheckpointReader&) = delete;
  CheckpointReader& operator=(const CheckpointReader&) = delete;
  StateIn root() const;
  std::string written_by() const { return written_by_; }  // "<version> (<git hash>)" of the writer

 private:
  std::unique_ptr<h5::File> file_;
  std::string written_by_;
};

// fsync of a file or a folder by path; throws IoError naming it.
void fsync_path(const std::string& path);

}  // namespace ripples
