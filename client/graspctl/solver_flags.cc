#include "client/graspctl/solver_flags.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/common/status_macros.h"
#include "core/mesh/mesh_loader.h"

namespace graspd::cli {

std::set<std::string> SolverValueFlags() {
  return {"contacts",  "mu",      "r",     "alpha",     "cone-edges",     "levels",
          "top-faces", "eta",     "rho",   "com",       "format",         "json",
          "seed",      "threads", "reach", "max-moved", "max-candidates", "contact-model",
          "gamma"};
}
std::set<std::string> SolverSwitches() { return {"no-adaptive"}; }

absl::StatusOr<SolverParameters> ParseSolverParameters(const CommandLine& cl) {
  SolverParameters p;
  ASSIGN_OR_RETURN(int64_t contacts, cl.GetInt("contacts", p.contacts));
  ASSIGN_OR_RETURN(p.friction.mu, cl.GetDouble("mu", p.friction.mu));
  ASSIGN_OR_RETURN(p.reach_bound, cl.GetDouble("r", p.reach_bound));
  ASSIGN_OR_RETURN(p.alpha, cl.GetDouble("alpha", p.alpha));
  ASSIGN_OR_RETURN(int64_t k, cl.GetInt("cone-edges", p.friction.cone_edges));
  ASSIGN_OR_RETURN(int64_t u, cl.GetInt("levels", p.coarsening_steps));
  ASSIGN_OR_RETURN(p.top_faces, cl.GetInt("top-faces", p.top_faces));
  ASSIGN_OR_RETURN(int64_t eta, cl.GetInt("eta", p.eta));
  ASSIGN_OR_RETURN(p.friction.torque_scale, cl.GetDouble("rho", p.friction.torque_scale));
  // Out-of-int range values become a value the validator rejects with its own message.
  auto clamp = [](int64_t v) { return static_cast<int>(std::clamp<int64_t>(v, -1, 1 << 30)); };
  p.contacts = clamp(contacts);
  p.friction.cone_edges = clamp(k);
  p.coarsening_steps = clamp(u);
  p.eta = clamp(eta);
  p.adaptive = !cl.Has("no-adaptive");
  const std::string reach = cl.GetString("reach", "strict");
  if (reach == "strict") {
    p.reach_mode = ReachMode::kStrict;
  } else if (reach == "paper") {
    p.reach_mode = ReachMode::kPaper;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("--reach must be strict or paper, not \"", reach, "\""));
  }
  ASSIGN_OR_RETURN(int64_t moved, cl.GetInt("max-moved", p.max_moved_contacts));
  p.max_moved_contacts = clamp(moved);
  ASSIGN_OR_RETURN(p.max_candidates_per_step,
                   cl.GetInt("max-candidates", p.max_candidates_per_step));
  if (cl.Has("com")) {
    std::vector<std::string> parts = absl::StrSplit(cl.GetString("com", ""), ',');
    double xyz[3];
    if (parts.size() != 3 || !absl::SimpleAtod(parts[0], &xyz[0]) ||
        !absl::SimpleAtod(parts[1], &xyz[1]) || !absl::SimpleAtod(parts[2], &xyz[2])) {
      return absl::InvalidArgumentError("--com expects X,Y,Z in the normalised frame");
    }
    p.friction.center_of_mass = Vec3(xyz[0], xyz[1], xyz[2]);
  }
  RETURN_IF_ERROR(ParseContactModel(cl, &p.friction));
  RETURN_IF_ERROR(ValidateSolverParameters(p));
  return p;
}

absl::Status ParseContactModel(const CommandLine& cl, FrictionModel* friction) {
  const std::string model = cl.GetString("contact-model", "point");
  if (model == "point") {
    friction->contact_model = ContactModel::kPoint;
  } else if (model == "soft") {
    friction->contact_model = ContactModel::kSoftFinger;
  } else {
    return absl::InvalidArgumentError(
        absl::StrCat("--contact-model must be point or soft, not \"", model, "\""));
  }
  if (cl.Has("gamma")) {
    if (friction->contact_model != ContactModel::kSoftFinger) {
      return absl::InvalidArgumentError(
          "--gamma is the torsional friction of soft fingers: add --contact-model soft");
    }
    ASSIGN_OR_RETURN(friction->torsional_friction,
                     cl.GetDouble("gamma", friction->torsional_friction));
  }
  return absl::OkStatus();
}

absl::StatusOr<GraspFaces> ParseFaceList(const std::string& flag, const std::string& text) {
  GraspFaces faces;
  for (absl::string_view f : absl::StrSplit(text, ',')) {
    int32_t face;
    if (!absl::SimpleAtoi(f, &face)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--", flag, " expects F1,F2,... (face indices), not \"", text, "\""));
    }
    faces.push_back(face);
  }
  return faces;
}

std::set<std::string> RestartValueFlags() {
  return {"init", "restarts", "faces", "budget", "budget-evals"};
}

absl::StatusOr<PlanBudget> ParsePlanBudget(const CommandLine& cl, const RestartOptions& options) {
  PlanBudget budget;
  ASSIGN_OR_RETURN(budget.seconds, cl.GetDouble("budget", 0.0));
  ASSIGN_OR_RETURN(budget.evaluations, cl.GetInt("budget-evals", 0));
  if ((cl.Has("budget") || cl.Has("budget-evals")) && !budget.active()) {
    return absl::InvalidArgumentError("--budget and --budget-evals must be above 0");
  }
  RETURN_IF_ERROR(ValidatePlanBudget(budget));
  if (budget.active()) RETURN_IF_ERROR(CheckBudgetStarts(options.init, options.restarts));
  return budget;
}

std::set<std::string> CertifyValueFlags() { return {"certify-seconds", "certify-nodes"}; }

absl::StatusOr<std::optional<server::CertifyBudget>> ParseCertifyBudget(const CommandLine& cl) {
  if (!cl.Has(kCertifySwitch) && !cl.Has("certify-seconds") && !cl.Has("certify-nodes")) {
    return std::nullopt;
  }
  ASSIGN_OR_RETURN(double seconds, cl.GetDouble("certify-seconds", 0.0));
  ASSIGN_OR_RETURN(int64_t nodes, cl.GetInt("certify-nodes", 0));
  return server::MakeCertifyBudget(seconds, nodes, "--certify-");
}

absl::StatusOr<RestartOptions> ParseRestartOptions(const CommandLine& cl) {
  RestartOptions options;
  const std::string init = cl.GetString("init", cl.Has("faces") ? "given" : "random");
  if (init == "random") {
    options.init = InitMethod::kRandom;
  } else if (init == "kmeans") {
    options.init = InitMethod::kKMeans;
  } else if (init == "coarse") {
    options.init = InitMethod::kCoarseBest;
  } else if (init == "given") {
    options.init = InitMethod::kGiven;
    ASSIGN_OR_RETURN(options.initial_faces, ParseFaceList("faces", cl.GetString("faces", "")));
  } else {
    return absl::InvalidArgumentError("--init must be random, kmeans, coarse or given");
  }
  ASSIGN_OR_RETURN(int64_t seed, cl.GetInt("seed", 0));
  ASSIGN_OR_RETURN(int64_t restarts, cl.GetInt("restarts", 1));
  options.seed = static_cast<uint64_t>(seed);
  // Out-of-range values become one the solver (or server) rejects with its own message.
  options.restarts = static_cast<int>(std::clamp<int64_t>(restarts, -1, 1 << 30));
  return options;
}

absl::StatusOr<LoadedHierarchy> LoadHierarchy(const std::string& path, const std::string& format,
                                              const SolverParameters& params) {
  const auto start = std::chrono::steady_clock::now();
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open mesh file ", path));
  std::ostringstream bytes;
  bytes << in.rdbuf();
  LoadMeshOptions options;
  if (!format.empty()) {
    ASSIGN_OR_RETURN(options.format, ParseMeshFormat(format));
  } else {
    options.format = MeshFormatFromFileName(path);
  }
  ASSIGN_OR_RETURN(LoadedMesh loaded, LoadMeshFromBytes(bytes.str(), options));
  ASSIGN_OR_RETURN(MeshHierarchy hierarchy,
                   MeshHierarchy::Build(loaded.mesh, {.coarsening_steps = params.coarsening_steps,
                                                      .top_faces = params.top_faces}));
  const MeshLoadReport& r = loaded.report;
  if (r.reoriented_faces > 0 || r.flipped_inside_out) {
    std::cerr << "note: " << path << ": " << r.reoriented_faces
              << " faces were re-oriented to agree with their neighbours"
              << (r.flipped_inside_out ? "; the mesh was inside out and was flipped" : "") << "\n";
  }
  if (r.degenerate_faces > 0) {
    std::cerr << "note: " << path << ": " << r.degenerate_faces
              << " zero-area faces keep their index but are never contacts\n";
  }
  return LoadedHierarchy{
      std::move(hierarchy), r,
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
}

}  // namespace graspd::cli
