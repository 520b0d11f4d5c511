// libFuzzer target over graspd's request decoding: bytes are parsed as the wire form of a
// graspd.v1 request and handed to the server's own conversions and checks
// (server/proto_conversions.h: SolverParametersFromProto, QualityParametersFromProto,
// InitMethodFromProto, MeshFormatFromProto), then, for requests those accept, to the core code
// the service runs on them: RunRestarts on a small fixed hierarchy (PlanRequest: parameters,
// init method, initial faces, restarts, seed), EvaluateGraspMetrics (EvaluateGraspRequest's
// points), and the result conversions back to protobuf. No network, no gRPC threads.
//
// Input: the first byte picks the message (byte % 3: PlanRequest, EvaluateGraspRequest,
// UploadMeshRequest), the rest is its serialised form. Checked beyond "no crash, no sanitizer
// report": parameters the conversions accept are finite and in the documented ranges, and the
// solver answers every accepted request with a result or a status carrying a message.
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "core/common/triangle_mesh.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/mesh/mesh_format.h"
#include "core/mesh/midpoint_subdivision.h"
#include "core/quality/objective.h"
#include "core/search/executor.h"
#include "core/search/restarts.h"
#include "graspd/v1/graspd.pb.h"
#include "server/proto_conversions.h"

namespace {

using graspd::MeshHierarchy;

[[noreturn]] void Fail(const char* what, const absl::Status& status = absl::OkStatus()) {
  std::fprintf(stderr, "request_fuzzer invariant broken: %s (%s)\n", what,
               status.ToString().c_str());
  std::abort();
}

// A closed, convex 192-face mesh (a cube subdivided twice, vertices pushed to the unit sphere):
// small enough that a whole multilevel plan takes a few milliseconds.
const graspd::TriangleMesh& PlanMesh() {
  static const graspd::TriangleMesh* mesh = [] {
    graspd::TriangleMesh cube;
    for (int i = 0; i < 8; ++i) {
      cube.vertices.emplace_back(i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0);
    }
    // Outward (counter-clockwise seen from outside) triangles of the six sides.
    cube.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                  {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    auto* out =
        new graspd::TriangleMesh(graspd::SubdivideMidpoint(graspd::SubdivideMidpoint(cube)));
    for (graspd::Vec3& v : out->vertices) v.normalize();
    return out;
  }();
  return *mesh;
}

// Hierarchies of PlanMesh by (u, o), built on first use; parameters the conversions accept can
// ask for any u in 0..20 and o >= 4, so the cache is bounded (beyond it: the default one).
const MeshHierarchy* HierarchyFor(int coarsening_steps, int top_faces) {
  static std::map<std::pair<int, int>, std::unique_ptr<MeshHierarchy>> cache;
  constexpr size_t kMaxEntries = 64;
  const std::pair<int, int> key(coarsening_steps, std::min(top_faces, 1000));
  auto it = cache.find(key);
  if (it != cache.end()) return it->second.get();
  if (cache.size() >= kMaxEntries) return HierarchyFor(4, 100);
  absl::StatusOr<MeshHierarchy> built =
      MeshHierarchy::Build(PlanMesh(), {.coarsening_steps = key.first, .top_faces = key.second});
  if (!built.ok()) Fail("the hierarchy of accepted parameters failed", built.status());
  return cache.emplace(key, std::make_unique<MeshHierarchy>(std::move(*built))).first->second.get();
}

void CheckAccepted(const graspd::SolverParameters& p) {
  if (p.contacts < 2 || p.contacts > 8) Fail("accepted contacts out of range");
  if (!std::isfinite(p.friction.mu) || p.friction.mu < 0) Fail("accepted a bad mu");
  if (p.friction.cone_edges < 3 || p.friction.cone_edges > 64) Fail("accepted bad cone_edges");
  if (!p.friction.center_of_mass.allFinite()) Fail("accepted a non-finite centre of mass");
  if (!std::isfinite(p.friction.torque_scale)) Fail("accepted a non-finite torque scale");
  if (!std::isfinite(p.alpha) || !std::isfinite(p.reach_bound)) Fail("accepted a non-finite");
  if (p.coarsening_steps < 0 || p.coarsening_steps > 20) Fail("accepted bad coarsening_steps");
  if (p.top_faces < 4) Fail("accepted top_faces < 4");
  if (p.eta < 1 || p.eta > 4) Fail("accepted eta out of range");
  if (!graspd::ValidateFrictionModel(p.friction).ok()) Fail("accepted a bad friction model");
  if (p.friction.contact_model == graspd::ContactModel::kSoftFinger &&
      !(p.friction.torsional_friction >= 0 && p.friction.torsional_friction <= 1)) {
    Fail("accepted gamma out of range");
  }
}

// A format hint is one of the enum's (unset: guessed) or a clear InvalidArgument.
void CheckFormat(graspd::v1::MeshFormat format, const std::string& file_name) {
  absl::StatusOr<graspd::MeshFormat> parsed =
      graspd::server::MeshFormatFromProto(format, file_name);
  if (!parsed.ok() && (parsed.status().code() != absl::StatusCode::kInvalidArgument ||
                       parsed.status().message().empty())) {
    Fail("format rejected without InvalidArgument and a message", parsed.status());
  }
  if (parsed.ok() != graspd::v1::MeshFormat_IsValid(format)) Fail("format check disagrees");
}

void FuzzPlan(const graspd::v1::PlanRequest& request) {
  CheckFormat(request.inline_mesh().format(), request.inline_mesh().file_name());
  absl::StatusOr<graspd::SolverParameters> params =
      graspd::server::SolverParametersFromProto(request.parameters());
  if (!params.ok()) {
    if (params.status().code() != absl::StatusCode::kInvalidArgument ||
        params.status().message().empty()) {
      Fail("parameters rejected without InvalidArgument and a message", params.status());
    }
    return;
  }
  CheckAccepted(*params);
  const int restarts = request.has_restarts() ? request.restarts() : 1;
  if (restarts < 1 || restarts > 10'000) return;  // the service's max_restarts check
  graspd::RestartOptions options;
  const absl::StatusOr<graspd::InitMethod> init =
      graspd::server::InitMethodFromProto(request.init_method(), request.initial_faces_size() > 0);
  if (!init.ok()) {
    if (init.status().code() != absl::StatusCode::kInvalidArgument ||
        init.status().message().empty()) {
      Fail("init_method rejected without InvalidArgument and a message", init.status());
    }
    return;
  }
  options.init = *init;
  if (request.initial_faces_size() > 0 && options.init != graspd::InitMethod::kGiven) return;
  options.seed = request.seed();
  // Restarts run one after the other here: a few are enough to cover the seeding and the pick
  // of the best; k-means runs its own number of starts.
  options.restarts = std::min(restarts, 3);
  options.initial_faces.assign(request.initial_faces().begin(), request.initial_faces().end());
  // As the service does with a deadline: bounded, whatever the parameters.
  graspd::StopToken stop(graspd::StopToken::Clock::now() + std::chrono::milliseconds(500));
  options.stop = &stop;
  const MeshHierarchy* hierarchy = HierarchyFor(params->coarsening_steps, params->top_faces);
  graspd::InlineExecutor executor;
  std::vector<graspd::v1::LevelUpdate> updates;
  absl::StatusOr<graspd::RestartsResult> result = graspd::RunRestarts(
      *hierarchy, *params, options, executor, [&](const graspd::LevelReport& report) {
        graspd::server::LevelUpdateToProto(report, &updates.emplace_back());
      });
  if (!result.ok()) {
    if (result.status().message().empty()) Fail("plan failed without a message", result.status());
    return;
  }
  graspd::v1::PlanResult out;
  graspd::server::GraspToProto(result->best().final_grasp, out.mutable_best());
  for (const graspd::RunResult& run : result->runs) {
    graspd::server::RunResultToProto(run, out.add_runs());
  }
  const int level0_faces = hierarchy->level(0).mesh_N.num_faces();
  for (int32_t face : out.best().faces()) {
    if (face < 0 || face >= level0_faces) Fail("the plan returned a face that does not exist");
  }
  std::string wire;
  out.SerializeToString(&wire);
}

void FuzzEvaluate(const graspd::v1::EvaluateGraspRequest& request) {
  absl::StatusOr<graspd::ObjectiveParameters> params =
      graspd::server::QualityParametersFromProto(request.parameters());
  if (!params.ok()) {
    if (params.status().code() != absl::StatusCode::kInvalidArgument ||
        params.status().message().empty()) {
      Fail("quality parameters rejected without InvalidArgument and a message", params.status());
    }
    return;
  }
  if (request.contacts_case() != graspd::v1::EvaluateGraspRequest::kPoints) return;
  // The service's checks of point contacts (evaluate_pipeline.cc, EvaluateGrasp).
  const graspd::v1::PointContacts& points = request.points();
  const int n = points.positions_size();
  if (n < 2 || n > 8 || points.normals_size() != n) return;
  std::vector<graspd::Vec3> contacts;
  std::vector<graspd::Vec3> normals;
  for (int i = 0; i < n; ++i) {
    const graspd::Vec3 p = graspd::server::Vec3FromProto(points.positions(i));
    const graspd::Vec3 normal = graspd::server::Vec3FromProto(points.normals(i));
    if (!p.allFinite() || !normal.allFinite()) return;
    if (std::abs(normal.norm() - 1.0) > 1e-3) return;
    contacts.push_back(p);
    normals.push_back(normal.normalized());
  }
  const graspd::GraspMetrics metrics = graspd::EvaluateGraspMetrics(
      contacts, normals, params->friction, params->reach_bound, params->alpha);
  graspd::v1::Grasp grasp;
  grasp.set_q(metrics.q);
  grasp.set_reachability(metrics.reachability);
  grasp.set_theta(metrics.theta);
  grasp.set_force_closed(metrics.force_closed);
}

void FuzzUpload(const graspd::v1::UploadMeshRequest& request) {
  const std::string& file_name = request.metadata().file_name();
  CheckFormat(request.metadata().format(), file_name);
  graspd::MeshFormatFromFileName(file_name);
  absl::StatusOr<graspd::MeshFormat> parsed = graspd::ParseMeshFormat(file_name);
  if (parsed.ok()) {
    if (graspd::ParseMeshFormat(graspd::MeshFormatName(*parsed)).value_or(graspd::MeshFormat{}) !=
        *parsed) {
      Fail("MeshFormatName does not round-trip");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const void* wire = data + 1;
  const int wire_size = static_cast<int>(size - 1);
  switch (data[0] % 3) {
    case 0: {
      graspd::v1::PlanRequest request;
      if (request.ParseFromArray(wire, wire_size)) FuzzPlan(request);
      break;
    }
    case 1: {
      graspd::v1::EvaluateGraspRequest request;
      if (request.ParseFromArray(wire, wire_size)) FuzzEvaluate(request);
      break;
    }
    default: {
      graspd::v1::UploadMeshRequest request;
      if (request.ParseFromArray(wire, wire_size)) FuzzUpload(request);
      break;
    }
  }
  return 0;
}
