#include "client/graspctl/batch_planners.h"

#include <algorithm>
#include <thread>

#include "absl/strings/str_cat.h"
#include "client/graspctl/commands.h"
#include "client/graspctl/result_json.h"
#include "client/graspd_client/conversions.h"
#include "core/mesh/mesh_loader.h"
#include "core/search/budget_planner.h"
#include "core/search/executor.h"
#include "core/search/restarts.h"

namespace graspd::cli {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

absl::StatusOr<MeshFormat> FormatOf(const std::string& mesh, const PlanSpec& spec) {
  if (spec.format.empty()) return MeshFormatFromFileName(mesh);
  return ParseMeshFormat(spec.format);
}

// Sleeps `delay` in short steps; false if `stop` fired meanwhile.
bool WaitUnlessStopped(std::chrono::milliseconds delay, const std::atomic<bool>& stop) {
  const auto until = Clock::now() + delay;
  while (Clock::now() < until) {
    if (stop.load()) return false;
    std::this_thread::sleep_for(
        std::min<Clock::duration>(std::chrono::milliseconds(50), until - Clock::now()));
  }
  return !stop.load();
}

}  // namespace

bool IsRetryable(absl::StatusCode code) {
  return code == absl::StatusCode::kUnavailable || code == absl::StatusCode::kResourceExhausted;
}

std::chrono::milliseconds RetryBackoff(int retry) {
  const int doublings = std::clamp(retry - 1, 0, 5);
  return std::min(std::chrono::milliseconds(250 << doublings), std::chrono::milliseconds(8000));
}

absl::StatusOr<std::shared_ptr<const client::MeshSource>> MeshFileCache::Read(
    const std::string& path, v1::MeshFormat format) {
  std::error_code error;
  const uintmax_t size = std::filesystem::file_size(path, error);
  const auto modified =
      error ? std::filesystem::file_time_type() : std::filesystem::last_write_time(path, error);
  const bool known = !error;
  if (known) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = files_.find(path);
    if (it != files_.end() && it->second.size == size && it->second.modified == modified &&
        it->second.format == format) {
      return it->second.mesh;
    }
  }
  absl::StatusOr<client::MeshSource> read = client::MeshSource::FromFile(path, format);
  if (!read.ok()) return read.status();
  auto mesh = std::make_shared<const client::MeshSource>(std::move(*read));
  if (!known) return mesh;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!files_.count(path)) order_.push_back(path);
  files_[path] = {size, modified, format, mesh};
  while (static_cast<int>(order_.size()) > entries_) {
    files_.erase(order_.front());
    order_.erase(order_.begin());
  }
  return mesh;
}

std::shared_ptr<const InProcessPlanner::Built> InProcessPlanner::Hierarchy(const std::string& key,
                                                                           const std::string& bytes,
                                                                           MeshFormat format,
                                                                           const PlanSpec& spec,
                                                                           bool* built_here) {
  std::promise<std::shared_ptr<const Built>> promise;
  std::unique_lock<std::mutex> lock(mutex_);
  if (auto it = cache_.find(key); it != cache_.end()) {
    *built_here = false;
    BuiltFuture future = it->second;
    lock.unlock();
    return future.get();
  }
  cache_[key] = promise.get_future().share();
  order_.push_back(key);
  // Plans still using an evicted hierarchy hold their own reference to it.
  while (static_cast<int>(order_.size()) > cache_entries_) {
    cache_.erase(order_.front());
    order_.erase(order_.begin());
  }
  lock.unlock();
  *built_here = true;
  auto built = std::make_shared<Built>();
  const auto start = Clock::now();
  absl::StatusOr<LoadedMesh> loaded = LoadMeshFromBytes(bytes, {.format = format});
  if (!loaded.ok()) {
    built->hierarchy = loaded.status();
  } else {
    built->hierarchy = MeshHierarchy::Build(
        loaded->mesh,
        {.coarsening_steps = spec.params.coarsening_steps, .top_faces = spec.params.top_faces});
  }
  built->build_seconds = SecondsSince(start);
  promise.set_value(built);
  return built;
}

BatchOutcome InProcessPlanner::Plan(const std::string& mesh, const PlanSpec& spec,
                                    const std::atomic<bool>& /*stop*/) {
  BatchOutcome outcome;
  outcome.server = "in-process";
  outcome.attempts = 1;
  absl::StatusOr<std::shared_ptr<const client::MeshSource>> source =
      files_.Read(mesh, v1::MESH_FORMAT_UNSPECIFIED);
  if (!source.ok()) {
    outcome.result = source.status();
    return outcome;
  }
  outcome.mesh_id = (*source)->id();
  absl::StatusOr<MeshFormat> format = FormatOf(mesh, spec);
  if (!format.ok()) {
    outcome.result = format.status();
    return outcome;
  }
  // The format decides how the bytes load, (u, o) what is built from them.
  const std::string key = absl::StrCat((*source)->id(), " ", MeshFormatName(*format), " ",
                                       spec.params.coarsening_steps, " ", spec.params.top_faces);
  bool built_here = false;
  std::shared_ptr<const Built> built =
      Hierarchy(key, (*source)->bytes(), *format, spec, &built_here);
  if (!built->hierarchy.ok()) {
    outcome.result = built->hierarchy.status();
    return outcome;
  }
  const MeshHierarchy& hierarchy = *built->hierarchy;
  InlineExecutor executor;
  const auto solve_start = Clock::now();
  absl::StatusOr<RestartsResult> runs;
  std::optional<BudgetResult> budget;
  if (spec.budget.active()) {
    absl::StatusOr<BudgetResult> planned =
        PlanWithinBudget(hierarchy, spec.params,
                         {.seed = spec.options.seed,
                          .budget = spec.budget,
                          .initial_faces = spec.options.initial_faces,
                          .workers = 1},
                         executor);
    if (!planned.ok()) {
      outcome.result = planned.status();
      return outcome;
    }
    runs = planned->runs;
    budget = std::move(*planned);
  } else {
    runs = RunRestarts(hierarchy, spec.params, spec.options, executor);
  }
  if (!runs.ok()) {
    outcome.result = runs.status();
    return outcome;
  }
  nlohmann::json plan =
      PlanJson(SummarizeHierarchy(mesh, hierarchy, built_here ? built->build_seconds : 0.0),
               spec.params, *runs, SecondsSince(solve_start));
  if (budget.has_value()) plan["budget"] = BudgetJson(spec.budget, *budget);
  // The certification `graspctl plan --certify` runs, on this plan's thread.
  if (spec.certify.has_value()) {
    absl::StatusOr<server::PlanCertification> certified = server::CertifyPlannedAnswer(
        hierarchy, spec.params, runs->best().final_grasp, *spec.certify, nullptr, nullptr);
    if (!certified.ok()) {
      outcome.result = certified.status();
      return outcome;
    }
    plan["optimality"] = OptimalityJson(*spec.certify, *certified);
  }
  if (const std::string warning = AnswerWarning(*runs, spec.params); !warning.empty()) {
    outcome.warning = warning;
  }
  outcome.result = std::move(plan);
  return outcome;
}

absl::StatusOr<v1::MeshStats> RemotePlanner::Stats(const client::GraspdClient& client,
                                                   const client::MeshSource& mesh) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = stats_.find(mesh.id());
    if (it != stats_.end()) return it->second;
  }
  v1::MeshStats stats;
  absl::StatusOr<v1::GetMeshResponse> info = client.GetMesh(mesh.id());
  if (info.ok()) {
    stats = info->stats();
  } else if (info.status().code() == absl::StatusCode::kNotFound) {
    // Gone since the plan (evicted, a restart): an upload answers with the stats too.
    absl::StatusOr<v1::UploadMeshResponse> uploaded = client.Upload(mesh);
    if (!uploaded.ok()) return uploaded.status();
    stats = uploaded->stats();
  } else {
    return info.status();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  stats_[mesh.id()] = stats;
  return stats;
}

BatchOutcome RemotePlanner::Plan(const std::string& mesh, const PlanSpec& spec,
                                 const std::atomic<bool>& stop) {
  BatchOutcome outcome;
  absl::StatusOr<MeshFormat> format = FormatOf(mesh, spec);
  if (!format.ok()) {
    outcome.result = format.status();
    return outcome;
  }
  absl::StatusOr<std::shared_ptr<const client::MeshSource>> read = files_.Read(
      mesh, spec.format.empty() ? v1::MESH_FORMAT_UNSPECIFIED : client::MeshFormatToProto(*format));
  if (!read.ok()) {
    outcome.result = read.status();
    return outcome;
  }
  const client::MeshSource& source = **read;
  outcome.mesh_id = source.id();

  v1::PlanRequest request;
  client::SolverParametersToProto(spec.params, request.mutable_parameters());
  request.set_init_method(InitMethodForRequest(spec.options.init));
  for (int32_t face : spec.options.initial_faces) request.add_initial_faces(face);
  request.set_restarts(spec.options.restarts);
  request.set_seed(spec.options.seed);
  if (spec.budget.active()) {
    request.mutable_budget()->set_seconds(spec.budget.seconds);
    request.mutable_budget()->set_evaluations(spec.budget.evaluations);
  }
  if (spec.certify.has_value()) {
    request.mutable_certify()->set_seconds(spec.certify->seconds);
    request.mutable_certify()->set_nodes(spec.certify->nodes);
  }

  for (int attempt = 1;; ++attempt) {
    const client::GraspdClient& client = clients_[next_.fetch_add(1) % clients_.size()];
    outcome.server = client.address();
    outcome.attempts = attempt;
    absl::StatusOr<client::PlanOutcome> plan = client.Plan(source, request);
    absl::Status status = plan.status();
    absl::StatusOr<v1::MeshStats> stats;
    if (status.ok()) {
      stats = Stats(client, source);
      status = stats.status();
    }
    if (status.ok()) {
      const v1::PlanResult& result = plan->result;
      nlohmann::json j = PlanJson(MeshSummaryFromServer(mesh, *stats, result, spec.params),
                                  spec.params, RestartsFromOutcome(*plan), plan->seconds);
      AddServedPlanJson(client.address(), *plan, spec.budget, j);
      if (const auto certification = CertificationFromResult(result);
          certification.has_value() && spec.certify.has_value()) {
        j["optimality"] = OptimalityJson(*spec.certify, *certification);
      }
      outcome.warning = result.warning();
      outcome.result = std::move(j);
      return outcome;
    }
    if (!IsRetryable(status.code()) || attempt >= max_attempts_) {
      outcome.result = status;
      return outcome;
    }
    if (!WaitUnlessStopped(RetryBackoff(attempt), stop)) {
      outcome.result = status;
      outcome.abandoned = true;
      return outcome;
    }
  }
}

}  // namespace graspd::cli
