// libFuzzer target: the bed-file reader. load_bed checks the input's integrity header (magic,
// length, SHA-256: io/sealed_file.hpp) before HDF5 parses any of it, then reads it as an HDF5 file,
// or throws IoError; anything else (another exception, a crash, a sanitizer report) is a defect.
// HDF5 itself is Debian's uninstrumented build: ASan sees its memory errors only through the calls
// it intercepts (malloc, memcpy...), and a crash inside it is reported like ours. HDF5 1.10.8
// crashes on some corrupt files (tests/data/fuzz/crashes/bed/hdf5_*): the header keeps them out.
#include "fuzz_support.hpp"
#include "ripples/io/run_output.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = ripples::fuzz::input_file(data, size);
  ripples::fuzz::expect_only<ripples::IoError>("load_bed", [&] {
    ripples::BedFileInfo info;
    ripples::ContactSprings springs;
    ripples::load_bed(path, &info, &springs);
  });
  return 0;
}
