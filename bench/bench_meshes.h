// Meshes for benchmarks: the bundled test meshes, and bigger ones made by subdivision.
#pragma once

#include <string>
#include <vector>

#include "core/common/triangle_mesh.h"
#include "core/mesh/midpoint_subdivision.h"

namespace graspd::bench {

// The bytes of tests/data/meshes/NAME, or of a path if NAME contains a '/'; exits with a message
// if it cannot be read.
std::string ReadMeshBytesOrDie(const std::string& name);
// ReadMeshBytesOrDie(name), loaded (format from the name); exits with a message on failure.
TriangleMesh LoadOrDie(const std::string& name);
// LoadOrDie(name) subdivided `times` times (x4 faces each).
TriangleMesh Subdivided(const std::string& name, int times);

double Median(std::vector<double> v);

}  // namespace graspd::bench
