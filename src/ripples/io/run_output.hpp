// HDF5 output of a run and the saved-bed file format.
//
// Run file layout (h5py: f["timeseries/kinetic_energy"][:], f["snapshots/000003/position"][:]):
//   /config                      string dataset: the effective configuration as TOML
//   attrs on /: ripples_version, git_hash, units = "d, sqrt(d/g), m"
//   /timeseries/<name>           1-D float64, extendible, one entry per row (column "time" first)
//   /snapshots/<NNNNNN>/         one group per snapshot, attrs time (float64), step (uint64)
//       position (N,3) float64 (x, 0, z), velocity (N,3) (vx, 0, vz), spin (N) (omega_y),
//       diameter (N), id (N) uint64, fixed (N) uint8
//   /tracks/ids (M) uint64, /tracks/time (T), /tracks/x (T,M), z, vx, vz, omega (T,M), extendible in T
// Beside it, <stem>.xdmf: a temporal collection of Polyvertex grids over the snapshots that
// ParaView opens directly (Xdmf3ReaderS), with diameter, velocity, spin, id as attributes.
//
// Bed file layout: /grains/{x, z, vx, vz, omega, diameter} float64 (N), /grains/fixed uint8 (N),
// /grains/id uint64 (N); attrs on /: format = "ripples-bed", format_version = 1, lx, height,
// floor ("rough" | "flat"). Optional, the contact history: /contacts/{id_a, id_b} uint64 (M),
// /contacts/spring float64 (M), /contacts/wall_id uint64 (W), /contacts/wall_spring float64 (W).
// A bed file is sealed: its 512-byte HDF5 user block holds its length and SHA-256, checked by
// load_bed before HDF5 reads it (sealed_file.hpp); h5py and h5dump skip the block.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "ripples/core/contact_springs.hpp"
#include "ripples/core/grains.hpp"

namespace ripples {

class StateOut;
class StateIn;

// Raised for a file that cannot be written, or a bed file that is missing, unreadable, corrupt,
// truncated or not a ripples bed.
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class RunOutput {
 public:
  // Creates (truncates) path. series_names are the time-series columns, the first one "time".
  RunOutput(const std::string& path, const std::string& config_toml,
            std::vector<std::string> series_names);
  // Reopens the run file of a resumed run and cuts it back to the state saved by save_state:
  // the extendible datasets to their row counts then, the snapshots to their number then, and
  // every object and root attribute written after it (rows, snapshots, the end-of-run averages)
  // removed, so that the resumed run writes them again. /config is replaced by config_toml if it
  // differs (a resume with another time.duration). Throws IoError if the file lacks what the
  // state names (it was damaged or replaced).
  // After it, write_array, write_attribute and set_tracks for a name that exists check that
  // the value is the same (IoError otherwise) and write nothing: the recorders of a resumed run
  // are constructed as for a new one.
  RunOutput(const std::string& path, const std::string& config_toml, std::vector<std::string> series_names,
            const StateIn& state);
  ~RunOutput();
  RunOutput(const RunOutput&) = delete;
  RunOutput& operator=(const RunOutput&) = delete;

  // One value per series column, in the order given at construction.
  void append_row(std::span<const real> values);
  // Writes /snapshots/<index>, and rewrites the XDMF file so that it lists every snapshot so far.
  void write_snapshot(std::uint64_t step, real time, const Grains& g);
  // Declares the tracked grains (their ids) once, before the first sample.
  void set_tracks(std::span<const std::uint64_t> ids);
  // One sample of every tracked grain; index[k] is the current array index of the k-th id.
  void append_track_sample(real time, const Grains& g, std::span<const std::size_t> index);
  // A fixed 1-D dataset (a grid, a time-averaged profile), written once; groups on its path are
  // created as needed. Name it with its full path: "/profiles/z".
  void write_array(const std::string& name, std::span<const real> values);
  // Appends one row to the extendible 2-D dataset `name` (rows x width), created by the first
  // call with the width of that row; later rows must have the same width.
  void append_array_row(const std::string& name, std::span<const real> row);
  // Appends one value to the extendible 1-D dataset `name`, created by the first call.
  void append_value(const std::string& name, real value);
  // A float64 attribute on the root group (a derived parameter, a unit conversion).
  void write_attribute(const std::string& name, real value);
  void flush();  // H5Fflush: everything written so far is readable if the process dies
  // flush() and fsync: on disk even if the machine stops. Between two flushes nothing is written
  // to the file's metadata (File::hold_metadata_until_flush), so a process killed at any moment
  // leaves the file as it was at the last flush, readable.
  void sync();
  // What a resumed run needs to cut the file back to this moment (checkpoint group "run_output").
  void save_state(StateOut& state) const;

  const std::string& path() const;
  std::size_t snapshot_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct BedFileInfo {
  real lx = 0, height = 0;
  std::string floor;  // "rough" or "flat"
};

void save_bed(const std::string& path, const Grains& g, const BedFileInfo& info,
              const ContactSprings& springs = {});
// Throws IoError naming the file and what is wrong (truncated, corrupt, unsealed, not a bed, bad
// values). A file without /contacts gives no springs.
Grains load_bed(const std::string& path, BedFileInfo* info, ContactSprings* springs = nullptr);

}  // namespace ripples
