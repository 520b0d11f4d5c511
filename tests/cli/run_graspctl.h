// Runs the real graspctl binary (GRASPCTL_PATH) as a user's shell would.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace graspd::testing {

struct GraspctlOutput {
  int exit_code;     // -1 if it did not exit normally
  std::string text;  // stdout and stderr
};

inline GraspctlOutput RunGraspctl(const std::string& args) {
  const std::string command = std::string(GRASPCTL_PATH) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string text;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) text.append(buffer, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text};
}

}  // namespace graspd::testing
