// What the reader fuzzers check on every input: a reader either refuses the bytes with
// InvalidArgument and a message, or gives a well-formed soup; the soup -> mesh step then either
// refuses it with InvalidArgument / ResourceExhausted or gives a mesh with in-range faces.
#pragma once

#include <cstdio>
#include <cstdlib>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/mesh/io/polygon_soup.h"
#include "core/mesh/io/soup_to_mesh.h"

namespace graspd::fuzz {

[[noreturn]] inline void Fail(const char* fuzzer, const char* what, const absl::Status& status) {
  std::fprintf(stderr, "%s invariant broken: %s (%s)\n", fuzzer, what, status.ToString().c_str());
  std::abort();
}

inline void CheckSoup(const char* fuzzer, const absl::StatusOr<PolygonSoup>& soup) {
  if (!soup.ok()) {
    if (soup.status().code() != absl::StatusCode::kInvalidArgument) {
      Fail(fuzzer, "a refusal that is not InvalidArgument", soup.status());
    }
    if (soup.status().message().empty()) Fail(fuzzer, "a refusal without a message", soup.status());
    return;
  }
  const std::vector<int64_t>& starts = soup->polygon_starts;
  if (starts.empty() || starts.front() != 0 ||
      starts.back() != static_cast<int64_t>(soup->corners.size())) {
    Fail(fuzzer, "polygon_starts do not span the corners", absl::OkStatus());
  }
  int64_t triangles = 0;
  for (size_t i = 1; i < starts.size(); ++i) {
    if (starts[i] < starts[i - 1]) Fail(fuzzer, "polygon_starts descend", absl::OkStatus());
    if (starts[i] - starts[i - 1] >= 3) triangles += starts[i] - starts[i - 1] - 2;
  }
  for (int32_t v : soup->corners) {
    if (v < 0 || v >= static_cast<int64_t>(soup->vertices.size())) {
      Fail(fuzzer, "a corner index out of range", absl::OkStatus());
    }
  }
  for (const Vec3& p : soup->vertices) {
    if (!p.allFinite()) Fail(fuzzer, "a non-finite vertex", absl::OkStatus());
  }

  const absl::StatusOr<SoupMesh> mesh = MeshFromPolygonSoup(*soup, {.max_faces = 200'000});
  if (!mesh.ok()) {
    const absl::StatusCode code = mesh.status().code();
    if (code != absl::StatusCode::kInvalidArgument &&
        code != absl::StatusCode::kResourceExhausted) {
      Fail(fuzzer, "a mesh refusal that is neither InvalidArgument nor ResourceExhausted",
           mesh.status());
    }
    return;
  }
  if (mesh->mesh.num_faces() != triangles) {
    Fail(fuzzer, "the fan does not give n - 2 triangles per polygon", absl::OkStatus());
  }
  for (const auto& f : mesh->mesh.faces) {
    for (int32_t v : f) {
      if (v < 0 || v >= mesh->mesh.num_vertices()) {
        Fail(fuzzer, "a face index out of range", absl::OkStatus());
      }
    }
  }
  if (mesh->input_vertices - mesh->joined_vertices != mesh->mesh.num_vertices()) {
    Fail(fuzzer, "the joined vertex count does not add up", absl::OkStatus());
  }
}

}  // namespace graspd::fuzz
