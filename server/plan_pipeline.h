// The Plan pipeline without its transport: the mesh (held, fetched from the shared store, or
// loaded inline), its hierarchy from the cache, the solve (a number of restarts, or within a
// budget), the optional certificate and the PlanResult. The gRPC reactor (rpc/plan.cc)
// checks the request, fills a PlanJob, runs this on a pool worker and streams what it reports;
// tests run it directly.
//
//   PlanJob job{.record = meshes.Get(id), .params = params};
//   job.restart_options.restarts = 1;
//   absl::StatusOr<v1::PlanResponse> result = RunPlan(services, job, stop, observer);
//
// Errors: NotFound for a mesh id no store holds; InvalidArgument (or ResourceExhausted) for
// an inline mesh that does not load; Cancelled, DeadlineExceeded or Unavailable once `stop` is
// requested (StoppedStatus); the solver's and the certificate's errors; Internal for an
// exception (never thrown out of RunPlan).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "core/common/stop_token.h"
#include "core/mesh/mesh_format.h"
#include "core/search/budget_planner.h"
#include "core/search/restarts.h"
#include "core/search/solver_parameters.h"
#include "graspd/v1/graspd.pb.h"
#include "server/drain_gate.h"
#include "server/hierarchy_cache.h"
#include "server/hierarchy_keys.h"
#include "server/mesh_store.h"
#include "server/plan_certification.h"
#include "server/server_stats.h"
#include "server/service_common.h"
#include "server/worker_pool.h"

namespace graspd::server {

// What a plan runs on. Everything must outlive the call.
struct PlanServices {
  MeshStore& meshes;
  HierarchyCache& hierarchies;
  WorkerPool& pool;  // the restarts run on it (the caller is one of its workers, or not)
  HierarchyKeys& hierarchy_keys;
  ServerStats& stats;
  const DrainGate& drain;  // for the status of a plan stopped by a shutdown
};

// One plan, checked (the parameters are valid, the mesh id well formed).
struct PlanJob {
  std::shared_ptr<const MeshRecord> record;  // null for an inline mesh or one to fetch
  // Not held locally but the mesh store has a shared store (Redis): looked up there by the
  // worker (never on a gRPC thread); NotFound if it is not there either.
  std::string fetch_mesh_id;
  std::string inline_data;
  MeshFormat inline_format = MeshFormat::kAuto;
  SolverParameters params;
  RestartOptions restart_options;  // .stop is set to RunPlan's `stop`
  PlanBudget budget;  // active: plan within it instead of restart_options.restarts runs
  std::optional<CertifyBudget> certify;  // set: certify the answer after the solve
  ServiceClock::time_point submitted = ServiceClock::now();
};

// What a running plan reports. Called from the runs, possibly concurrently: thread-safe.
class PlanObserver {
 public:
  virtual ~PlanObserver() = default;
  // An intermediate message (level_update, best_update or bound_update), in the order made.
  virtual void OnUpdate(v1::PlanResponse message) = 0;
  // What the request's log line says, filled in as the plan goes.
  virtual void SetMeshId(const std::string& id) = 0;
  virtual void AddLogField(std::string key, std::string value) = 0;
};

// Runs `job` to its end: the final message (its result) or why it failed. Records the plan's
// times in services.stats and the hierarchy key in services.hierarchy_keys. `stop` ends it
// early (checked between the steps and within the solver).
absl::StatusOr<v1::PlanResponse> RunPlan(const PlanServices& services, PlanJob& job,
                                         StopToken& stop, PlanObserver& observer);

}  // namespace graspd::server
