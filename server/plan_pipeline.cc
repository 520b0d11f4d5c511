#include "server/plan_pipeline.h"

#include <atomic>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/proto_conversions.h"

namespace graspd::server {
namespace {

absl::StatusOr<v1::PlanResponse> RunPlanUnguarded(const PlanServices& services, PlanJob& job,
                                                  StopToken& stop, PlanObserver& observer,
                                                  double queue_seconds) {
  if (stop.StopRequested()) return StoppedStatus(stop, services.drain);
  if (!job.fetch_mesh_id.empty()) {
    CacheSource load = CacheSource::kCache;
    job.record = services.meshes.GetOrFetch(job.fetch_mesh_id, &stop, &load);
    if (stop.StopRequested()) return StoppedStatus(stop, services.drain);
    if (job.record == nullptr) return MeshNotFound(job.fetch_mesh_id);
    observer.AddLogField("load", std::string(SourceName(load)));
  } else if (job.record == nullptr) {
    absl::StatusOr<MeshPutResult> put =
        services.meshes.Put(job.inline_data, job.inline_format, &stop);
    if (!put.ok()) return put.status();
    job.record = put->record;
    observer.SetMeshId(job.record->id);
    observer.AddLogField("load", std::string(SourceName(put->source)));
  }
  const MeshRecord& record = *job.record;
  const HierarchyKey key{.mesh_id = record.id,
                         .coarsening_steps = job.params.coarsening_steps,
                         .top_faces = job.params.top_faces};
  services.hierarchy_keys.Note(key.mesh_id, key.coarsening_steps, key.top_faces);
  const ServiceClock::time_point build_start = ServiceClock::now();
  CacheSource source = CacheSource::kBuilt;
  absl::StatusOr<HierarchyCache::Ptr> hierarchy = services.hierarchies.GetOrBuildWithSource(
      key, [&] { return HierarchyCache::Build(record.loaded.mesh, key.options()); }, &source,
      &stop);
  const double build_seconds = SecondsSince(build_start);
  // As PlanResult documents: a hierarchy another request was building counts as cached (so
  // of concurrent identical Plans exactly one reports a build).
  const bool from_cache = source != CacheSource::kBuilt;
  observer.AddLogField("cache_hit", from_cache ? "1" : "0");
  observer.AddLogField("hierarchy", std::string(SourceName(source)));
  observer.AddLogField("build_ms", Millis(build_seconds));
  if (!hierarchy.ok()) return hierarchy.status();

  // Streams one update; called from the runs (possibly concurrently), and the observer may
  // block (backpressure). A failure stops the plan, which then ends with an internal error.
  std::atomic<bool> callback_failed{false};
  auto send = [&](auto fill) {
    try {
      v1::PlanResponse message;
      fill(message);
      observer.OnUpdate(std::move(message));
    } catch (...) {
      callback_failed = true;
      stop.RequestStop();
    }
  };
  auto on_level = [&](const LevelReport& report) {
    send([&](v1::PlanResponse& m) { LevelUpdateToProto(report, m.mutable_level_update()); });
  };
  const ServiceClock::time_point solve_start = ServiceClock::now();
  PoolExecutor executor(&services.pool);
  absl::StatusOr<RestartsResult> result;
  std::optional<v1::BudgetReport> budget_report;
  if (job.budget.active()) {
    auto on_best = [&](const BestUpdate& best) {
      send([&](v1::PlanResponse& m) { BestUpdateToProto(best, m.mutable_best_update()); });
    };
    BudgetOptions options{.seed = job.restart_options.seed,
                          .budget = job.budget,
                          .initial_faces = job.restart_options.initial_faces,
                          .workers = services.pool.threads(),
                          .stop = &stop};
    absl::StatusOr<BudgetResult> planned =
        PlanWithinBudget(**hierarchy, job.params, options, executor, on_level, on_best);
    if (planned.ok()) {
      budget_report.emplace();
      budget_report->set_runs(static_cast<int32_t>(planned->runs.runs.size()));
      budget_report->set_discarded_runs(planned->discarded_runs);
      budget_report->set_evaluations(planned->evaluations);
      budget_report->set_coarse_evaluations(planned->coarse_evaluations);
      budget_report->set_seconds(planned->seconds);
      result = std::move(planned->runs);
    } else {
      result = planned.status();
    }
  } else {
    result = RunRestarts(**hierarchy, job.params, job.restart_options, executor, on_level);
  }
  const double solve_seconds = SecondsSince(solve_start);
  observer.AddLogField("solve_ms", Millis(solve_seconds));
  if (callback_failed) return absl::InternalError("internal error while streaming a level update");
  if (stop.StopRequested()) return StoppedStatus(stop, services.drain);
  if (!result.ok()) return result.status();

  // On this worker, with its own budget; the call's stop token ends it too, and then the
  // call ends stopped (its bound is only reported to a call still alive).
  std::optional<PlanCertification> certification;
  if (job.certify.has_value()) {
    auto on_bound = [&](const CertifyProgress& progress) {
      send(
          [&](v1::PlanResponse& m) { CertifyProgressToProto(progress, m.mutable_bound_update()); });
    };
    absl::StatusOr<PlanCertification> certified = CertifyPlannedAnswer(
        **hierarchy, job.params, result->best().final_grasp, *job.certify, &stop, on_bound);
    if (callback_failed) {
      return absl::InternalError("internal error while streaming a bound update");
    }
    if (stop.StopRequested()) return StoppedStatus(stop, services.drain);
    if (!certified.ok()) return certified.status();
    observer.AddLogField("certify_ms", Millis(certified->seconds));
    observer.AddLogField("gap", absl::StrFormat("%.4f", certified->gap));
    certification = std::move(*certified);
  }

  v1::PlanResponse message;
  v1::PlanResult& out = *message.mutable_result();
  out.set_mesh_id(record.id);
  GraspToProto(certification.has_value() ? certification->best : result->best().final_grasp,
               out.mutable_best());
  if (certification.has_value()) OptimalityToProto(*certification, out.mutable_optimality());
  out.set_best_run(result->best_run);
  // A certificate's reachable grasp answers the warning about an unreachable one.
  if (!certification.has_value() || !certification->from_certificate) {
    out.set_warning(AnswerWarning(*result, job.params));
  }
  if (budget_report.has_value()) *out.mutable_budget() = *budget_report;
  for (const RunResult& run : result->runs) RunResultToProto(run, out.add_runs());
  out.set_hierarchy_from_cache(from_cache);
  out.set_queue_seconds(queue_seconds);
  out.set_build_seconds(build_seconds);
  out.set_solve_seconds(solve_seconds);
  for (int l = 0; l < (*hierarchy)->num_levels(); ++l) {
    out.add_level_faces((*hierarchy)->level(l).mesh_N.num_faces());
  }
  services.stats.RecordPlanTimes(queue_seconds, build_seconds, solve_seconds);
  return message;
}

}  // namespace

absl::StatusOr<v1::PlanResponse> RunPlan(const PlanServices& services, PlanJob& job,
                                         StopToken& stop, PlanObserver& observer) {
  job.restart_options.stop = &stop;
  const double queue_seconds = SecondsSince(job.submitted);
  observer.AddLogField("queue_ms", Millis(queue_seconds));
  std::optional<v1::PlanResponse> answer;
  const absl::Status status = GuardedStatus([&]() -> absl::Status {
    absl::StatusOr<v1::PlanResponse> planned =
        RunPlanUnguarded(services, job, stop, observer, queue_seconds);
    if (!planned.ok()) return planned.status();
    answer = std::move(*planned);
    return absl::OkStatus();
  });
  if (!status.ok()) return status;
  return std::move(*answer);
}

}  // namespace graspd::server
