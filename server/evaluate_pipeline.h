// The EvaluateGrasp pipeline without its transport: the contacts (faces of a stored mesh, or
// points with normals) checked, and scored as the planner scores a grasp. The gRPC reactor
// (rpc/evaluate_grasp.cc) runs it on a pool worker; tests run it directly.
//
//   v1::EvaluateGraspResponse response;
//   RequestLog log;
//   absl::Status status = EvaluateGrasp(meshes, request, &response, &log);
//
// Errors: InvalidArgument for parameters out of range, a malformed mesh id, 2 > contacts > 8,
// a face that does not exist, is repeated or has zero area, non-finite points or normals, and
// normals not of unit length (within 1e-3); NotFound for a mesh no store holds. The messages
// say what to send instead.
#pragma once

#include "absl/status/status.h"
#include "graspd/v1/graspd.pb.h"
#include "server/mesh_store.h"
#include "server/request_log.h"

namespace graspd::server {

// Fills response->grasp and what the request's log line says (`log`: params digest, mesh id,
// contacts). A mesh held by another replica is fetched from the shared store: call it on a
// pool worker, never on a gRPC thread.
absl::Status EvaluateGrasp(MeshStore& meshes, const v1::EvaluateGraspRequest& request,
                           v1::EvaluateGraspResponse* response, RequestLog* log);

}  // namespace graspd::server
