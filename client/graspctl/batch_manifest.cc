#include "client/graspctl/batch_manifest.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "client/graspctl/result_json.h"
#include "client/graspctl/solver_flags.h"
#include "core/common/status_macros.h"
#include "core/mesh/mesh_format.h"

namespace graspd::cli {
namespace {

namespace fs = std::filesystem;

// How a manifest value becomes a flag's text.
enum class Kind { kInteger, kNumber, kString, kList, kBool };

const std::map<std::string, Kind>& ManifestKeys() {
  static const auto* keys = new std::map<std::string, Kind>{{"contacts", Kind::kInteger},
                                                            {"mu", Kind::kNumber},
                                                            {"r", Kind::kNumber},
                                                            {"alpha", Kind::kNumber},
                                                            {"cone-edges", Kind::kInteger},
                                                            {"levels", Kind::kInteger},
                                                            {"top-faces", Kind::kInteger},
                                                            {"eta", Kind::kInteger},
                                                            {"rho", Kind::kNumber},
                                                            {"com", Kind::kList},
                                                            {"reach", Kind::kString},
                                                            {"max-moved", Kind::kInteger},
                                                            {"max-candidates", Kind::kInteger},
                                                            {"contact-model", Kind::kString},
                                                            {"gamma", Kind::kNumber},
                                                            {"seed", Kind::kInteger},
                                                            {"restarts", Kind::kInteger},
                                                            {"init", Kind::kString},
                                                            {"faces", Kind::kList},
                                                            {"budget", Kind::kNumber},
                                                            {"budget-evals", Kind::kInteger},
                                                            {"format", Kind::kString},
                                                            {"certify-seconds", Kind::kNumber},
                                                            {"certify-nodes", Kind::kInteger},
                                                            {"certify", Kind::kBool},
                                                            {"adaptive", Kind::kBool}};
  return *keys;
}

std::string Dump(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

bool IsInteger(const nlohmann::json& v) {
  if (v.is_number_integer()) return true;
  return v.is_number_float() && std::isfinite(v.get<double>()) &&
         v.get<double>() == std::floor(v.get<double>()) && std::abs(v.get<double>()) < 9e15;
}

std::string IntegerText(const nlohmann::json& v) {
  if (v.is_number_unsigned()) return std::to_string(v.get<uint64_t>());
  return std::to_string(v.is_number_integer() ? v.get<int64_t>()
                                              : static_cast<int64_t>(v.get<double>()));
}

// The flag text of `value` for `key`, or InvalidArgument naming the key.
absl::StatusOr<std::string> FlagText(const std::string& key, Kind kind,
                                     const nlohmann::json& value) {
  auto wrong = [&](absl::string_view wanted) {
    return absl::InvalidArgumentError(
        absl::StrCat("\"", key, "\" must be ", wanted, ", not ", Dump(value)));
  };
  switch (kind) {
    case Kind::kInteger:
      if (!IsInteger(value)) return wrong("an integer");
      return IntegerText(value);
    case Kind::kNumber:
      if (!value.is_number()) return wrong("a number");
      return IsInteger(value) ? IntegerText(value) : Dump(value);
    case Kind::kString:
      if (!value.is_string()) return wrong("a string");
      return value.get<std::string>();
    case Kind::kBool:
      if (!value.is_boolean()) return wrong("true or false");
      if (key == "adaptive") return value.get<bool>() ? "false" : "true";  // no-adaptive's value
      return value.get<bool>() ? "true" : "false";
    case Kind::kList: {
      const bool faces = key == "faces";
      if (!value.is_array() || value.empty() || (!faces && value.size() != 3)) {
        return wrong(faces ? "a list of face indices" : "a list [x, y, z]");
      }
      std::vector<std::string> parts;
      for (const nlohmann::json& v : value) {
        if (faces ? !IsInteger(v) : !v.is_number()) {
          return wrong(faces ? "a list of face indices" : "a list [x, y, z] of numbers");
        }
        parts.push_back(IsInteger(v) ? IntegerText(v) : Dump(v));
      }
      return absl::StrJoin(parts, ",");
    }
  }
  return wrong("valid");
}

std::string KnownKeys() {
  std::vector<std::string> names = {"mesh"};
  for (const auto& [key, kind] : ManifestKeys()) {
    names.push_back(absl::StrReplaceAll(key, {{"-", "_"}}));
  }
  return absl::StrJoin(names, ", ");
}

}  // namespace

absl::StatusOr<std::vector<BatchInput>> ListMeshFolder(const std::string& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    return absl::InvalidArgumentError(absl::StrCat(dir, " is not a folder"));
  }
  std::vector<std::string> paths;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, error);
  for (; !error && it != fs::recursive_directory_iterator(); it.increment(error)) {
    if (!it->is_regular_file(error)) continue;
    const std::string path = it->path().string();
    if (MeshFormatFromFileName(path) != MeshFormat::kAuto) paths.push_back(path);
  }
  if (error) {
    return absl::InvalidArgumentError(absl::StrCat("cannot list ", dir, ": ", error.message()));
  }
  std::sort(paths.begin(), paths.end());
  std::vector<BatchInput> inputs;
  for (std::string& path : paths) inputs.push_back({.mesh = std::move(path)});
  return inputs;
}

absl::StatusOr<BatchInput> ParseManifestRow(const std::string& line,
                                            const std::string& manifest_dir) {
  const nlohmann::json row = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (row.is_discarded() || !row.is_object()) {
    return absl::InvalidArgumentError(
        "not a JSON object; each line is {\"mesh\": \"path\", ...parameters}");
  }
  BatchInput input;
  if (!row.contains("mesh") || !row["mesh"].is_string() || row["mesh"].get<std::string>().empty()) {
    return absl::InvalidArgumentError("\"mesh\" (the mesh file's path) is missing or not a string");
  }
  const fs::path mesh = row["mesh"].get<std::string>();
  input.mesh = (mesh.is_relative() && !manifest_dir.empty() ? fs::path(manifest_dir) / mesh : mesh)
                   .lexically_normal()
                   .string();
  for (const auto& [name, value] : row.items()) {
    if (name == "mesh") continue;
    const std::string key = absl::StrReplaceAll(name, {{"_", "-"}});
    auto known = ManifestKeys().find(key);
    if (known == ManifestKeys().end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("unknown key \"", name, "\" (keys: ", KnownKeys(), ")"));
    }
    ASSIGN_OR_RETURN(std::string text, FlagText(name, known->second, value));
    input.overrides[key == "adaptive" ? "no-adaptive" : key] = std::move(text);
  }
  return input;
}

absl::StatusOr<std::vector<BatchInput>> ReadManifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::InvalidArgumentError(absl::StrCat("cannot read the manifest ", path));
  const std::string dir = fs::path(path).parent_path().string();
  std::vector<BatchInput> inputs;
  std::string line;
  for (int64_t number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    absl::StatusOr<BatchInput> input = ParseManifestRow(line, dir);
    if (input.ok()) {
      input->line = number;
      inputs.push_back(std::move(*input));
      continue;
    }
    // The mesh is named when the row has one, so the error row says which mesh it was.
    BatchInput bad{.line = number};
    const nlohmann::json row = nlohmann::json::parse(line, nullptr, false);
    if (row.is_object() && row.contains("mesh") && row["mesh"].is_string()) {
      bad.mesh = row["mesh"].get<std::string>();
    }
    bad.error = absl::InvalidArgumentError(
        absl::StrCat("manifest ", path, " line ", number, ": ", input.status().message()));
    inputs.push_back(std::move(bad));
  }
  return inputs;
}

std::set<std::string> PlanValueFlags() {
  std::set<std::string> flags = SolverValueFlags();
  flags.merge(RestartValueFlags());
  flags.merge(CertifyValueFlags());
  flags.erase("json");     // a batch writes --out
  flags.erase("threads");  // a batch runs --concurrency plans, each on one thread
  return flags;
}

std::set<std::string> PlanSwitches() {
  std::set<std::string> switches = SolverSwitches();
  switches.insert(kCertifySwitch);
  return switches;
}

PlanFlags PlanFlagsOf(const CommandLine& cl) {
  PlanFlags flags;
  for (const std::string& flag : PlanValueFlags()) {
    if (cl.Has(flag)) flags[flag] = cl.GetString(flag, "");
  }
  flags["no-adaptive"] = cl.Has("no-adaptive") ? "true" : "false";
  flags[kCertifySwitch] = cl.Has(kCertifySwitch) ? "true" : "false";
  return flags;
}

absl::StatusOr<PlanSpec> ResolvePlanSpec(const PlanFlags& base, const PlanFlags& overrides) {
  PlanFlags merged = base;
  for (const auto& [flag, value] : overrides) merged[flag] = value;
  std::vector<std::string> args;
  for (const auto& [flag, value] : merged) {
    if (flag == "no-adaptive" || flag == kCertifySwitch) {
      if (value == "true") args.push_back(absl::StrCat("--", flag));
    } else {
      args.push_back(absl::StrCat("--", flag, "=", value));
    }
  }
  ASSIGN_OR_RETURN(CommandLine cl, CommandLine::Parse(args, PlanValueFlags(), PlanSwitches()));
  PlanSpec spec;
  ASSIGN_OR_RETURN(spec.params, ParseSolverParameters(cl));
  ASSIGN_OR_RETURN(spec.options, ParseRestartOptions(cl));
  ASSIGN_OR_RETURN(spec.budget, ParsePlanBudget(cl, spec.options));
  ASSIGN_OR_RETURN(spec.certify, ParseCertifyBudget(cl));
  spec.format = cl.GetString("format", "");
  if (!spec.format.empty()) RETURN_IF_ERROR(ParseMeshFormat(spec.format).status());
  spec.json = ParametersJson(spec.params);
  spec.json["init"] = StartName(spec.options.init);
  spec.json["seed"] = spec.options.seed;
  spec.json["restarts"] = spec.options.restarts;
  if (!spec.options.initial_faces.empty()) spec.json["faces"] = spec.options.initial_faces;
  if (spec.budget.active()) {
    spec.json["budget"] = {{"seconds", spec.budget.seconds},
                           {"evaluations", spec.budget.evaluations}};
  }
  if (!spec.format.empty()) spec.json["format"] = spec.format;
  if (spec.certify.has_value()) {
    spec.json["certify"] = {{"seconds", spec.certify->seconds}, {"nodes", spec.certify->nodes}};
  }
  return spec;
}

}  // namespace graspd::cli
