// Self-contained HTML pages of a plan (`graspctl plan --html`, `graspctl view`): the viewer
// bundle (client/viewer) and a scene JSON in one file that works from file:// with no network.
//
// The scene, in <script type="application/json" id="graspd-scene">:
//   {"format": "graspd-viewer-scene", "version": 1,
//    "plan": the plan JSON as `--json` writes it (README "Machine-readable output"),
//    "geometry": per hierarchy level, level 0 first: {"level", "faces", "vertices": [x, y, z,
//                ...] (level 0's normalised frame), "triangles": [a, b, c, ...]},
//    "paths": per level of the plan's best run, top first: {"level", "midpoints": the contact
//             points of every grasp in the level's "path" ([step][contact][xyz])}}
#pragma once

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "nlohmann/json.hpp"

namespace graspd::cli {

// False when graspctl was built without the viewer (GRASPD_BUILD_VIEWER=OFF).
bool ViewerAvailable();
// The error --html gives then.
absl::Status ViewerUnavailableError();

// InvalidArgument unless `plan` (a plan JSON) was made on `hierarchy`: the same face count on
// every level, every face it names in range, and its final contacts at those faces' midpoints.
// `mesh_name` names the mesh in the message.
absl::Status CheckPlanMatchesHierarchy(const nlohmann::json& plan, const MeshHierarchy& hierarchy,
                                       const std::string& mesh_name);

// The scene JSON text (see above), with every '<' escaped as \u003c so that it cannot end the
// <script> element it is embedded in. Checks the plan first (CheckPlanMatchesHierarchy).
absl::StatusOr<std::string> ViewerSceneJson(const nlohmann::json& plan,
                                            const MeshHierarchy& hierarchy,
                                            const std::string& mesh_name);

// The page: `title` (HTML-escaped here), the scene JSON text, the bundle.
std::string ViewerHtml(const std::string& title, const std::string& scene_json);

// Checks, builds and writes the page to `path`.
absl::Status WriteViewerPage(const std::string& path, const nlohmann::json& plan,
                             const MeshHierarchy& hierarchy, const std::string& mesh_name);

}  // namespace graspd::cli
