#include "server/evaluate_pipeline.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/mesh/contact_surface.h"
#include "core/mesh/normalizing_frame.h"
#include "core/quality/objective.h"
#include "server/proto_conversions.h"
#include "server/service_common.h"

namespace graspd::server {
namespace {

constexpr double kUnitTolerance = 1e-3;

absl::Status EvaluateUnguarded(MeshStore& meshes, const v1::EvaluateGraspRequest& request,
                               v1::EvaluateGraspResponse* response, RequestLog* log) {
  absl::StatusOr<ObjectiveParameters> params = QualityParametersFromProto(request.parameters());
  if (!params.ok()) return params.status();
  log->params_digest = QualityParamsDigest(params->friction, params->alpha, params->reach_bound);
  std::vector<Vec3> contacts_N;
  std::vector<Vec3> normals;
  v1::Grasp& grasp = *response->mutable_grasp();
  grasp.set_level(0);
  auto count_ok = [](int n) { return n >= 2 && n <= 8; };
  switch (request.contacts_case()) {
    case v1::EvaluateGraspRequest::kFaces: {
      const v1::FaceContacts& faces = request.faces();
      log->mesh_id = faces.mesh_id();
      log->fields.emplace_back("contacts", absl::StrCat("faces:", faces.faces_size()));
      if (!count_ok(faces.faces_size())) {
        return absl::InvalidArgumentError(
            absl::StrCat("faces has ", faces.faces_size(), " entries: give 2 to 8 faces"));
      }
      const absl::Status id_status = CheckMeshId("faces.mesh_id", faces.mesh_id());
      if (!id_status.ok()) return id_status;
      // On a pool worker: a mesh held by another replica is fetched from the shared store.
      std::shared_ptr<const MeshRecord> record = meshes.GetOrFetch(faces.mesh_id());
      if (record == nullptr) return MeshNotFound(faces.mesh_id());
      const TriangleMesh& mesh_O = record->loaded.mesh;
      const NormalizingFrame frame = record->stats.frame();
      // The chosen faces alone, in the normalised frame: ContactSurface gives the same
      // midpoints and normals as on the whole level 0.
      TriangleMesh chosen_N;
      for (int i = 0; i < faces.faces_size(); ++i) {
        const int32_t face = faces.faces(i);
        if (face < 0 || face >= mesh_O.num_faces()) {
          return absl::InvalidArgumentError(absl::StrCat(
              "face ", face, " does not exist: the mesh has faces 0..", mesh_O.num_faces() - 1));
        }
        for (int j = 0; j < i; ++j) {
          if (faces.faces(j) == face) {
            return absl::InvalidArgumentError(
                absl::StrCat("face ", face, " is repeated: give distinct faces"));
          }
        }
        const int32_t base = static_cast<int32_t>(chosen_N.vertices.size());
        for (int32_t v : mesh_O.faces[face]) {
          chosen_N.vertices.push_back(frame.ToNormalized(mesh_O.vertices[v]));
        }
        chosen_N.faces.push_back({base, base + 1, base + 2});
        grasp.add_faces(face);
      }
      const ContactSurface surface(chosen_N);
      for (int i = 0; i < surface.num_faces(); ++i) {
        if (!surface.usable(i)) {
          return absl::InvalidArgumentError(
              absl::StrCat("face ", faces.faces(i), " has zero area and cannot be a contact"));
        }
        contacts_N.push_back(surface.midpoint(i));
        normals.push_back(surface.inward_normal(i));
        Vec3ToProto(frame.ToSource(surface.midpoint(i)), grasp.add_contacts_original());
      }
      break;
    }
    case v1::EvaluateGraspRequest::kPoints: {
      const v1::PointContacts& points = request.points();
      log->fields.emplace_back("contacts", absl::StrCat("points:", points.positions_size()));
      if (!count_ok(points.positions_size())) {
        return absl::InvalidArgumentError(absl::StrCat("positions has ", points.positions_size(),
                                                       " entries: give 2 to 8 contacts"));
      }
      if (points.normals_size() != points.positions_size()) {
        return absl::InvalidArgumentError(
            absl::StrCat("normals has ", points.normals_size(), " entries but positions has ",
                         points.positions_size(), ": give one normal per contact"));
      }
      for (int i = 0; i < points.positions_size(); ++i) {
        const Vec3 p = Vec3FromProto(points.positions(i));
        const Vec3 n = Vec3FromProto(points.normals(i));
        if (!p.allFinite() || !n.allFinite()) {
          return absl::InvalidArgumentError(
              absl::StrCat("contact ", i, " has a non-finite position or normal"));
        }
        if (std::abs(n.norm() - 1.0) > kUnitTolerance) {
          return absl::InvalidArgumentError(absl::StrCat("normal ", i, " has length ", n.norm(),
                                                         ": give unit vectors (within ",
                                                         kUnitTolerance, ")"));
        }
        contacts_N.push_back(p);
        normals.push_back(n.normalized());
      }
      break;
    }
    default:
      return absl::InvalidArgumentError(
          "EvaluateGraspRequest has no contacts: set faces or points");
  }
  // Scored in ascending face order, the order the planner scores grasps in, so a planned
  // grasp's Q, R and theta come back bit for bit (floating-point sums depend on the order).
  std::vector<int> order(contacts_N.size());
  std::iota(order.begin(), order.end(), 0);
  if (request.contacts_case() == v1::EvaluateGraspRequest::kFaces) {
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return request.faces().faces(a) < request.faces().faces(b); });
  }
  std::vector<Vec3> sorted_contacts;
  std::vector<Vec3> sorted_normals;
  for (int i : order) {
    sorted_contacts.push_back(contacts_N[i]);
    sorted_normals.push_back(normals[i]);
  }
  const GraspMetrics metrics = EvaluateGraspMetrics(
      sorted_contacts, sorted_normals, params->friction, params->reach_bound, params->alpha);
  for (const Vec3& p_N : contacts_N) Vec3ToProto(p_N, grasp.add_contacts_normalized());
  for (const Vec3& n : normals) Vec3ToProto(n, grasp.add_normals());
  grasp.set_q(metrics.q);
  grasp.set_reachability(metrics.reachability);
  grasp.set_theta(metrics.theta);
  grasp.set_force_closed(metrics.force_closed);
  grasp.set_reachable(metrics.reachability <= params->reach_bound);
  return absl::OkStatus();
}

}  // namespace

absl::Status EvaluateGrasp(MeshStore& meshes, const v1::EvaluateGraspRequest& request,
                           v1::EvaluateGraspResponse* response, RequestLog* log) {
  return GuardedStatus([&] { return EvaluateUnguarded(meshes, request, response, log); });
}

}  // namespace graspd::server
