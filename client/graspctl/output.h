// How graspctl subcommands report: errors on stderr with an exit code, JSON files.
#pragma once

#include <string>

#include "absl/status/status.h"
#include "nlohmann/json.hpp"

namespace graspd::cli {

// Prints "graspctl COMMAND: MESSAGE" on stderr. Exit code 2 for InvalidArgument (fix the
// command line or the input), 1 for everything else.
int Fail(const std::string& command, const absl::Status& status);

// Writes `j` (indented) to `path`; false if the file cannot be written.
bool WriteJsonFile(const std::string& path, const nlohmann::json& j);

}  // namespace graspd::cli
