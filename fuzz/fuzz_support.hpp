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

// For entry points with several documented error types (IoError, ConfigError, NumericalFault):
// any of Expected is a refusal, which must carry a message; anything else aborts.
template <class... Expected>
struct Refusals;
template <>
struct Refusals<> {
  template <class F>
  static void run(const char*, F& f) { f(); }
};
template <class E, class... Rest>
struct Refusals<E, Rest...> {
  template <class F>
  static void run(const char* reader, F& f) {
    try {
      Refusals<Rest...>::run(reader, f);
    } catch (const E& e) {
      if (*e.what() == '\0') {
        std::fprintf(stderr, "%s: refused the input with an empty message\n", reader);
        std::abort();
      }
      if (std::getenv("RIPPLES_FUZZ_VERBOSE")) std::fprintf(stderr, "%s: refused: %s\n", reader, e.what());
    }
  }
};
template <class... Expected, class F>
void expect_one_of(const char* reader, F&& f) {
  try {
    Refusals<Expected...>::run(reader, f);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: exception of an undocumented type: %s\n", reader, e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "%s: exception that is not a std::exception\n", reader);
    std::abort();
  }
}

// Runs f(). An exception of type Expected (with a message) is a refused input, which is fine; any
// other exception breaks the reader's contract ("bad input gets a clear error"), so it aborts and
// libFuzzer saves the input as a crash.
template <class Expected, class F>
void expect_only(const char* reader, F&& f) {
  expect_one_of<Expected>(reader, f);
}

// While alive, what the code under test prints to stderr through stdio (its progress lines,
// warnings) goes to /dev/null, unless RIPPLES_FUZZ_VERBOSE is set; the sanitizers' reports and
// libFuzzer's own output do not go through stdio and are not affected.
class QuietStderr {
 public:
  QuietStderr() {
    static FILE* const null = std::getenv("RIPPLES_FUZZ_VERBOSE") ? nullptr : std::fopen("/dev/null", "w");
    if (null) stderr = null;
  }
  ~QuietStderr() { stderr = saved_; }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  FILE* saved_ = stderr;
};

// A directory of this process's own in $TMPDIR (the targets that write a run folder).
inline std::string own_dir(const std::string& tag) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/ripples-fuzz-" + std::to_string(getpid()) + "-" + tag;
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
