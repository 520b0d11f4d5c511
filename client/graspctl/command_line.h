// A small parser for graspctl's "SUBCOMMAND POSITIONAL... --flag value --switch" syntax, so that
// flags keep the dashed spellings the README documents (--cone-edges, --no-adaptive).
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace graspd::cli {

class CommandLine {
 public:
  // `value_flags` take a value (--name V or --name=V); `switches` take none.
  static absl::StatusOr<CommandLine> Parse(const std::vector<std::string>& args,
                                           const std::set<std::string>& value_flags,
                                           const std::set<std::string>& switches);

  const std::vector<std::string>& positional() const { return positional_; }
  bool Has(const std::string& flag) const { return values_.count(flag) || switches_.count(flag); }
  std::string GetString(const std::string& flag, const std::string& fallback) const;
  // InvalidArgument naming the flag when the value is not a number.
  absl::StatusOr<double> GetDouble(const std::string& flag, double fallback) const;
  absl::StatusOr<int64_t> GetInt(const std::string& flag, int64_t fallback) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
  std::set<std::string> switches_;
};

}  // namespace graspd::cli
