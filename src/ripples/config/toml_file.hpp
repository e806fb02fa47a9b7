// Reading TOML files with the messages of the configuration reader, for every TOML the program
// reads (cases, sweep files, threshold and summary files): both throw ConfigError.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <toml++/toml.h>

namespace ripples {

// The whole file; a missing, unreadable or non-regular file (a FIFO, a device) is a ConfigError
// "<context><path>: cannot read: <why>".
std::string read_text_file(const std::filesystem::path& path, std::string_view context);

// Parses TOML text; a syntax error is a ConfigError "<origin>: TOML syntax error at line L, column C: ...".
toml::table parse_toml(const std::string& text, const std::string& origin);

}  // namespace ripples
