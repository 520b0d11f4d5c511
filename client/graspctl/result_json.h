// The JSON forms graspctl prints and writes. Scripts depend on them: keep field names stable
// (README "Machine-readable output" documents every field).
#pragma once

#include <string>

#include "core/baselines/random_sampling.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/search/restarts.h"
#include "nlohmann/json.hpp"

namespace graspd::cli {

nlohmann::json ParametersJson(const SolverParameters& params);
nlohmann::json HierarchyJson(const MeshHierarchy& hierarchy, double build_seconds);
// A grasp: faces, contacts (normalised), normals, contacts_original, Q, R, theta, force_closed.
nlohmann::json GraspJson(const GraspReport& grasp);
// One level of a run: level, faces, grasp_faces, Q, R, theta, force_closed, steps, moves,
// evaluations (cumulative full Q evaluations), lut_hits, bounded, seconds (since run start),
// path (the grasp after each move on this level).
nlohmann::json LevelJson(const LevelReport& level);
nlohmann::json RunJson(const RunResult& run);
// The whole plan: mesh, parameters, levels + final of the best run, every run, best_run.
nlohmann::json PlanJson(const std::string& mesh_file, const MeshHierarchy& hierarchy,
                        double build_seconds, const SolverParameters& params,
                        const RestartsResult& result, double seconds);
nlohmann::json SampleJson(const std::string& mesh_file, const MeshHierarchy& hierarchy,
                          const SolverParameters& params, const SamplingResult& result);

// One human-readable line for a refined level (what `graspctl plan` prints as it goes).
std::string LevelLine(const LevelReport& level);

}  // namespace graspd::cli
