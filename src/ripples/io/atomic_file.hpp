// A file written under a temporary name beside its target and renamed over it on commit(), so
// that a reader sees the old file or the new one, never a partial one. Private to ripples_io.
#pragma once

#include <fmt/format.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <utility>

#include "ripples/io/run_output.hpp"

namespace ripples {

class AtomicFile {
 public:
  explicit AtomicFile(std::string target) : target_(std::move(target)), temp_(target_ + ".tmp") {}
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    std::error_code ignored;
    if (!committed_) std::filesystem::remove(temp_, ignored);
  }

  const std::string& temp_path() const { return temp_; }
  void commit() {
    std::error_code ec;
    // Never replace a device, a FIFO or a folder (ripples bed -o /dev/null as root would).
    const auto st = std::filesystem::symlink_status(target_, ec);
    if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
      throw IoError(fmt::format("'{}': exists and is not a regular file; not replacing it", target_));
    ec.clear();
    std::filesystem::rename(temp_, target_, ec);
    if (ec)
      throw IoError(
          fmt::format("'{}': cannot rename '{}' to it: {}", target_, temp_, ec.message()));
    committed_ = true;
  }

 private:
  std::string target_, temp_;
  bool committed_ = false;
};

}  // namespace ripples
