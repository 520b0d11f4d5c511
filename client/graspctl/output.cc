#include "client/graspctl/output.h"

#include <fstream>
#include <iostream>

namespace graspd::cli {

int Fail(const std::string& command, const absl::Status& status) {
  std::cerr << "graspctl " << command << ": " << status.message() << "\n";
  return status.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
}

bool WriteJsonFile(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(1) << "\n";
  return static_cast<bool>(out);
}

}  // namespace graspd::cli
