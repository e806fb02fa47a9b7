// libFuzzer target: the TOML config reader. parse_config accepts the text or throws ConfigError;
// anything else (another exception, a crash, a sanitizer report) is a defect. An accepted config
// prints (to_toml) to text that parse_config accepts and that prints the same again.
#include <cstdio>
#include <cstdlib>

#include "fuzz_support.hpp"
#include "ripples/config/config.hpp"

namespace {
// Relative bed.csv paths resolve here, where the corpus's grains.csv lies.
const std::string kBaseDir = RIPPLES_TEST_DATA_DIR "/config";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ripples::fuzz::expect_only<ripples::ConfigError>("parse_config", [&] {
    const std::string printed = ripples::to_toml(ripples::parse_config(text, "fuzz.toml", kBaseDir));
    std::string reprinted;
    try {
      reprinted = ripples::to_toml(ripples::parse_config(printed, "printed.toml", kBaseDir));
    } catch (const ripples::ConfigError& e) {
      std::fprintf(stderr, "to_toml printed a config that parse_config refuses: %s\n%s\n", e.what(),
                   printed.c_str());
      std::abort();
    }
    if (reprinted != printed) {
      std::fprintf(stderr, "to_toml is not a fixed point:\n%s\n--- read back and printed:\n%s\n",
                   printed.c_str(), reprinted.c_str());
      std::abort();
    }
  });
  return 0;
}
