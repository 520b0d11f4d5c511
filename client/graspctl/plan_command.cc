// graspctl plan / sample: the solver and the random-sampling baseline, in-process.
#include <chrono>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "client/graspctl/commands.h"
#include "client/graspctl/result_json.h"
#include "client/graspctl/solver_flags.h"
#include "core/baselines/random_sampling.h"
#include "core/search/restarts.h"

namespace graspd::cli {
namespace {

int Fail(const std::string& command, const absl::Status& status) {
  std::cerr << "graspctl " << command << ": " << status.message() << "\n";
  return status.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
}

bool WriteJson(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(1) << "\n";
  return static_cast<bool>(out);
}

}  // namespace

int RunPlanCommand(const std::vector<std::string>& args) {
  std::set<std::string> value_flags = SolverValueFlags();
  value_flags.insert({"init", "restarts", "faces"});
  auto cl = CommandLine::Parse(args, value_flags, SolverSwitches());
  if (!cl.ok()) return Fail("plan", cl.status());
  if (cl->positional().size() != 1) {
    std::cerr << "usage: graspctl plan MESH [parameters] [--json OUT] (graspctl --help)\n";
    return 2;
  }
  auto params = ParseSolverParameters(*cl);
  if (!params.ok()) return Fail("plan", params.status());

  RestartOptions options;
  const std::string init = cl->GetString("init", cl->Has("faces") ? "given" : "random");
  if (init == "random") {
    options.init = InitMethod::kRandom;
  } else if (init == "kmeans") {
    options.init = InitMethod::kKMeans;
  } else if (init == "given") {
    options.init = InitMethod::kGiven;
    for (absl::string_view f : absl::StrSplit(cl->GetString("faces", ""), ',')) {
      int32_t face;
      if (!absl::SimpleAtoi(f, &face)) {
        return Fail("plan", absl::InvalidArgumentError("--faces expects F1,F2,... (integers)"));
      }
      options.initial_faces.push_back(face);
    }
  } else {
    return Fail("plan", absl::InvalidArgumentError("--init must be random, kmeans or given"));
  }
  auto seed = cl->GetInt("seed", 0);
  auto restarts = cl->GetInt("restarts", 1);
  auto threads = cl->GetInt("threads", std::max(1u, std::thread::hardware_concurrency()));
  if (!seed.ok()) return Fail("plan", seed.status());
  if (!restarts.ok()) return Fail("plan", restarts.status());
  if (!threads.ok()) return Fail("plan", threads.status());
  options.seed = static_cast<uint64_t>(*seed);
  options.restarts = static_cast<int>(std::clamp<int64_t>(*restarts, -1, 1 << 30));

  const std::string mesh_file = cl->positional()[0];
  auto loaded = LoadHierarchy(mesh_file, cl->GetString("format", ""), *params);
  if (!loaded.ok()) return Fail("plan", loaded.status());
  const MeshHierarchy& hierarchy = loaded->hierarchy;
  std::cout << "mesh " << mesh_file << ": " << hierarchy.level(0).contacts.num_faces() << " faces, "
            << hierarchy.num_levels() << " levels, built in " << loaded->build_seconds << " s\n";

  std::mutex print_mutex;
  auto on_level = [&](const LevelReport& level) {
    std::lock_guard<std::mutex> lock(print_mutex);
    std::cout << LevelLine(level) << std::endl;
  };
  ThreadExecutor executor(static_cast<int>(std::clamp<int64_t>(*threads, 1, 256)));
  const auto start = std::chrono::steady_clock::now();
  auto result = RunRestarts(hierarchy, *params, options, executor, on_level);
  if (!result.ok()) return Fail("plan", result.status());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const GraspReport& best = result->best().final_grasp;
  std::cout << "best run " << result->best_run << ": faces";
  for (int32_t f : best.faces) std::cout << " " << f;
  std::cout << "  Q " << best.q << "  R " << best.reachability << "  theta " << best.theta
            << (best.force_closed ? "  force-closed" : "  NOT force-closed") << "  (" << seconds
            << " s)\n";
  if (cl->Has("json")) {
    const std::string out = cl->GetString("json", "");
    if (!WriteJson(out, PlanJson(mesh_file, hierarchy, loaded->build_seconds, *params, *result,
                                 seconds))) {
      std::cerr << "graspctl plan: cannot write " << out << "\n";
      return 1;
    }
  }
  return 0;
}

int RunSampleCommand(const std::vector<std::string>& args) {
  std::set<std::string> value_flags = SolverValueFlags();
  value_flags.insert("samples");
  auto cl = CommandLine::Parse(args, value_flags, SolverSwitches());
  if (!cl.ok()) return Fail("sample", cl.status());
  if (cl->positional().size() != 1) {
    std::cerr << "usage: graspctl sample MESH --samples N [parameters] [--json OUT]\n";
    return 2;
  }
  auto params = ParseSolverParameters(*cl);
  if (!params.ok()) return Fail("sample", params.status());
  SamplingOptions options;
  auto samples = cl->GetInt("samples", options.samples);
  auto seed = cl->GetInt("seed", 0);
  if (!samples.ok()) return Fail("sample", samples.status());
  if (!seed.ok()) return Fail("sample", seed.status());
  options.samples = *samples;
  options.seed = static_cast<uint64_t>(*seed);

  const std::string mesh_file = cl->positional()[0];
  // The baseline samples the input mesh only: no coarsening needed.
  SolverParameters flat = *params;
  flat.coarsening_steps = 0;
  auto loaded = LoadHierarchy(mesh_file, cl->GetString("format", ""), flat);
  if (!loaded.ok()) return Fail("sample", loaded.status());
  auto result = SampleBestReachable(loaded->hierarchy, *params, options);
  if (!result.ok()) return Fail("sample", result.status());
  const GraspReport& best = result->best;
  std::cout << "best of " << result->reachable_samples << " reachable grasps (" << result->draws
            << " draws): faces";
  for (int32_t f : best.faces) std::cout << " " << f;
  std::cout << "  Q " << best.q << "  R " << best.reachability << "  theta " << best.theta
            << (best.force_closed ? "  force-closed" : "  NOT force-closed") << "  ("
            << result->seconds << " s, " << result->counters.full_evaluations
            << " full evaluations)\n";
  if (cl->Has("json")) {
    const std::string out = cl->GetString("json", "");
    if (!WriteJson(out, SampleJson(mesh_file, loaded->hierarchy, *params, *result))) {
      std::cerr << "graspctl sample: cannot write " << out << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace graspd::cli
