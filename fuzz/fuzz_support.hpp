// Shared by the libFuzzer targets fuzz_<name>.cpp: the contract check and the input as a file.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

namespace ripples::fuzz {

// Runs f(). An exception of type Expected is a refused input, which is fine; any other exception
// breaks the reader's contract ("bad input gets a clear error"), so it aborts and libFuzzer saves
// the input as a crash.
template <class Expected, class F>
void expect_only(const char* reader, F&& f) {
  try {
    f();
  } catch (const Expected&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: exception of an undocumented type: %s\n", reader, e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "%s: exception that is not a std::exception\n", reader);
    std::abort();
  }
}

// Writes the input to this process's file in $TMPDIR (rewritten every run) and returns its path,
// for readers that take a path.
inline const std::string& input_file(const std::uint8_t* data, std::size_t size) {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/ripples-fuzz-" + std::to_string(getpid());
  }();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

}  // namespace ripples::fuzz
