// graspctl's subcommands. Each returns the process exit code and prints its own errors.
#pragma once

#include <string>
#include <vector>

namespace graspd::cli {

// graspctl quality FILE.json: Q, R, theta, force_closed of every grasp in the file.
int RunQualityCommand(const std::vector<std::string>& args);
// graspctl plan MESH [parameters] [--json OUT]: the multilevel solver, in-process.
int RunPlanCommand(const std::vector<std::string>& args);
// graspctl sample MESH --samples N [parameters] [--json OUT]: the random-sampling baseline.
int RunSampleCommand(const std::vector<std::string>& args);

}  // namespace graspd::cli
