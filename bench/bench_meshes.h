// Meshes for benchmarks: the bundled test meshes, and bigger ones made by subdivision.
#pragma once

#include <string>
#include <vector>

#include "core/common/triangle_mesh.h"
#include "core/mesh/midpoint_subdivision.h"

namespace graspd::bench {

// tests/data/meshes/NAME, or a path if NAME contains a '/'; exits with a message on failure.
TriangleMesh LoadOrDie(const std::string& name);
// LoadOrDie(name) subdivided `times` times (x4 faces each).
TriangleMesh Subdivided(const std::string& name, int times);

double Median(std::vector<double> v);

}  // namespace graspd::bench
