// libFuzzer target behind the seal: bed files with wrong content. The input is a list of edits
// (h5_edits.hpp) of one of the beds in tests/data/fuzz/bed/ (rough.h5, flat.h5, no_contacts.h5),
// made with the HDF5 API and sealed again (seal_file), so that load_bed parses it. load_bed must
// accept it or throw IoError; a bed it accepts then starts a run as `ripples run` with
// bed.source = "file" does (run_case: the checks against the configuration, the bed measure of
// the wind, the Simulation), with or without wind, stopped after two steps: that accepts it or
// throws IoError, ConfigError or NumericalFault. Anything else is a defect.
// The last byte (FuzzedDataProvider takes numbers from the end) picks the bed (byte % 3) and the wind ((byte / 3) % 3: none, with bed following,
// with a given bed volume fraction).
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>

#include "fuzz_support.hpp"
#include "h5_edits.hpp"
#include "ripples/config/config.hpp"
#include "ripples/io/run_output.hpp"
#include "ripples/io/sealed_file.hpp"
#include "ripples/run/faults.hpp"
#include "ripples/run/run.hpp"

namespace {

struct Base {
  std::vector<std::uint8_t> bytes;
  ripples::BedFileInfo info;
};
std::vector<Base> bases;
std::string dir;

struct Stop {};  // thrown by the step hook: the run started, which is all this target checks

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  dir = ripples::fuzz::own_dir("bed");
  std::filesystem::create_directories(dir);
  std::atexit([] {  // a crashed process leaves its folder as it was
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  });
  for (const char* name : {"rough.h5", "flat.h5", "no_contacts.h5"}) {
    const std::string path = std::string(RIPPLES_TEST_DATA_DIR) + "/fuzz/bed/" + name;
    Base b;
    b.bytes = ripples::fuzz::read_bytes(path);
    ripples::load_bed(path, &b.info);
    bases.push_back(std::move(b));
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const auto select = in.ConsumeIntegral<std::uint8_t>();
  const Base& base = bases[select % bases.size()];
  const int wind = select / bases.size() % 3;
  const std::string path = dir + "/bed.h5";
  ripples::fuzz::write_bytes(path, base.bytes);
  if (!ripples::fuzz::edit_h5(path, in)) return 0;
  ripples::fuzz::reseal(path);

  bool loaded = false;
  ripples::fuzz::expect_only<ripples::IoError>("load_bed", [&] {
    ripples::BedFileInfo info;
    ripples::ContactSprings springs;
    ripples::load_bed(path, &info, &springs);
    loaded = true;
  });
  if (!loaded) return 0;

  const std::string toml = fmt::format(
      "[domain]\nlx = {:.17g}\nheight = {:.17g}\nfloor = \"{}\"\n"
      "[bed]\nsource = \"file\"\nfile = \"{}\"\n"
      "[time]\nduration = 1\n"
      "[wind]\nenabled = {}\nbed_following = {}\nbed_volume_fraction = {}\n"
      "[output]\ndir = \"{}/run\"\nprogress_interval = 0\ncheckpoint_interval = 0\ncheckpoint_wall_interval = 0\n",
      base.info.lx, base.info.height, base.info.floor, path, wind > 0 ? "true" : "false",
      wind == 1 ? "true" : "false", wind == 2 ? "0.6" : "0", dir);
  const ripples::Config cfg = ripples::parse_config(toml, "fuzz_bed_edit");
  ripples::RunHooks hooks;
  int steps = 0;
  hooks.after_step = [&](ripples::Simulation&) {
    if (++steps == 2) throw Stop{};
  };
  ripples::fuzz::expect_one_of<ripples::IoError, ripples::ConfigError, ripples::NumericalFault>("run_case", [&] {
    const ripples::fuzz::QuietStderr quiet;
    try {
      ripples::run_case(cfg, hooks);
    } catch (const Stop&) {
    }
  });
  return 0;
}
