// Shared by fuzz_checkpoint_edit.cpp and fuzz_runfile_edit.cpp: `ripples resume` of a run folder
// whose checkpoint.h5 or run.h5 was edited (h5_edits.hpp).
//
// At start-up each base case of tests/data/fuzz/resume_base/ (still.toml: no wind; wind.toml:
// wind, bed following, transport diagnostics, quiescent bed) is run to its end by run_case in a
// folder of this process's own, and its files are kept in memory (run.h5 of the wind case is
// about 6 MB, mostly empty chunks: made here rather than kept in the repository). For each input
// the folder is written anew, the edits are applied to the one file (a checkpoint is then sealed
// again: the digest passes and CheckpointReader parses it), and resume_case runs on it as
// `ripples resume DIR` does: the checkpoint reader, the configuration check, the Simulation
// restored from the state, RunOutput reopening run.h5 and cutting it back, every recorder's
// load_state, the fault scan, then up to three steps (or, with --duration at the checkpoint's
// time, no step and the end-of-run output: final snapshot, final bed, summaries). It must finish or throw IoError,
// ConfigError or NumericalFault, with a message; anything else is a defect.
// The last byte of the input picks the base (byte % 2) and the duration ((byte / 2) % 2: the
// checkpoint's time, or three steps more).
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include "fuzz_support.hpp"
#include "h5_edits.hpp"
#include "ripples/config/config.hpp"
#include "ripples/io/checkpoint.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/io/sealed_file.hpp"
#include "ripples/run/faults.hpp"
#include "ripples/run/run.hpp"

namespace ripples::fuzz {

struct ResumeBase {
  std::map<std::string, std::vector<std::uint8_t>> files;  // by name in the run folder
  real time = 0, dt = 0;                                  // of the checkpoint
};

class ResumeTarget {
 public:
  // file: "checkpoint.h5" or "run.h5", the one the edits apply to.
  explicit ResumeTarget(std::string file) : file_(std::move(file)), dir_(own_dir("resume")) {
    namespace fs = std::filesystem;
    for (const char* name : {"still", "wind"}) {
      const std::string toml = std::string(RIPPLES_TEST_DATA_DIR) + "/fuzz/resume_base/" + name + ".toml";
      Config cfg = load_config_file(toml);
      cfg.output.dir = dir_;
      fs::remove_all(dir_);
      {
        const QuietStderr quiet;
        run_case(cfg);
      }
      ResumeBase b;
      for (const char* f : {"config.toml", "checkpoint.h5", "run.h5", "run.xdmf"})
        b.files[f] = read_bytes(dir_ + "/" + f);
      const CheckpointReader reader(dir_ + "/checkpoint.h5");
      b.time = reader.root().get_real("time");
      b.dt = reader.root().group("simulation").get_real("dt");
      bases_.push_back(std::move(b));
    }
  }

  ~ResumeTarget() {  // at exit; a crashed process leaves its folder as it was
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  ResumeTarget(const ResumeTarget&) = delete;
  ResumeTarget& operator=(const ResumeTarget&) = delete;

  void run(const std::uint8_t* data, std::size_t size) {
    namespace fs = std::filesystem;
    FuzzedDataProvider in(data, size);
    const auto select = in.ConsumeIntegral<std::uint8_t>();
    const ResumeBase& base = bases_[select % bases_.size()];
    const bool longer = select / bases_.size() % 2;
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (const auto& [name, bytes] : base.files) write_bytes(dir_ + "/" + name, bytes);
    const std::string path = dir_ + "/" + file_;
    if (!edit_h5(path, in)) return;
    if (file_ == "checkpoint.h5") reseal(path);

    RunHooks hooks;
    int steps = 0;
    hooks.after_step = [&](Simulation&) {
      if (++steps == 3) throw Stop{};
    };
    // (Without --duration a finished run is refused: its last step ends up to dt/2 past time.duration.)
    const real duration = longer ? base.time + 3 * base.dt : base.time;
    expect_one_of<IoError, ConfigError, NumericalFault>("resume_case", [&] {
      const QuietStderr quiet;
      try {
        resume_case(dir_, duration, hooks);
      } catch (const Stop&) {
      }
    });
  }

 private:
  struct Stop {};  // thrown by the step hook: three steps are enough
  std::string file_, dir_;
  std::vector<ResumeBase> bases_;
};

}  // namespace ripples::fuzz

// The libFuzzer entry points of a resume target whose edits apply to `file` in the run folder.
#define RIPPLES_RESUME_FUZZ_TARGET(file)                                                  \
  namespace {                                                                             \
  std::unique_ptr<ripples::fuzz::ResumeTarget> resume_target;                             \
  }                                                                                       \
  extern "C" int LLVMFuzzerInitialize(int*, char***) {                                    \
    resume_target = std::make_unique<ripples::fuzz::ResumeTarget>(file);                  \
    return 0;                                                                             \
  }                                                                                       \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {     \
    resume_target->run(data, size);                                                       \
    return 0;                                                                             \
  }
