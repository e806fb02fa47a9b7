// libFuzzer target: the checkpoint reader. CheckpointReader checks the file's integrity header
// (io/sealed_file.hpp) before HDF5 parses it, then its format; the reads of a resume's first
// steps follow (the root's scalars, the saved configuration, a group and its arrays). Each
// accepts the input or throws IoError; anything else (another exception, a crash, a sanitizer
// report) is a defect. The state parts' own load_state checks live in the engine, not here.
#include "fuzz_support.hpp"
#include "ripples/io/checkpoint.hpp"
#include "ripples/io/run_output.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = ripples::fuzz::input_file(data, size);
  ripples::fuzz::expect_only<ripples::IoError>("CheckpointReader", [&] {
    const ripples::CheckpointReader reader(path);
    const ripples::StateIn root = reader.root();
    (void)root.get_real("time");
    (void)root.get_uint("step");
    (void)root.get_string("config");
    const ripples::StateIn run_output = root.group("run_output");
    (void)run_output.get_uint("snapshots");
    (void)run_output.get_reals("snapshot_time");
    (void)run_output.get_uints("rows");
    (void)run_output.get_string("extendible");
  });
  return 0;
}
