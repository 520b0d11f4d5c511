// Shared helpers for the test suites: test data paths and the reference quality vectors.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/common/eigen_types.h"

namespace graspd::testing {

// Absolute path of a file under tests/data/, e.g. TestDataPath("meshes/cube.obj").
std::string TestDataPath(const std::string& relative);
// The whole file; aborts the test binary if it cannot be read.
std::string ReadFileOrDie(const std::string& path);

// One record of tests/data/quality_vectors.json or soft_finger_vectors.json (fields as in
// tests/data/README.md).
struct QualityVector {
  int id = -1;
  std::string mesh;            // relative to tests/data, e.g. "meshes/stanford-bunny.obj"
  std::vector<int> faces;      // 0-based, file order after fan triangulation
  std::vector<Vec3> contacts;  // normalised frame
  std::vector<Vec3> normals;   // inward, unit
  double mu = 1.0;
  int k = 8;
  Vec3 com = Vec3::Zero();
  double rho = 1.0;
  double r = 0.5;
  double alpha = 4.0;
  bool soft_finger = false;  // contact_model "soft_finger"
  double gamma = 0.0;        // its torsional coefficient
  double q = 0.0;
  double reachability = 0.0;
  double theta = 0.0;
  bool force_closed = false;
  std::optional<double> hull_margin;
};

// Per mesh: the reference normalisation (file coordinates).
struct ReferenceMesh {
  std::string file;
  int vertices = 0;
  int faces = 0;
  Vec3 normalization_center = Vec3::Zero();
  double normalization_scale = 1.0;
};

// `file` is relative to tests/data.
std::vector<QualityVector> LoadQualityVectors(const std::string& file = "quality_vectors.json");
std::vector<ReferenceMesh> LoadReferenceMeshes();

// The tolerance of tests/data/README.md: |x - ref| <= 1e-9 + 1e-6 |ref|.
inline bool WithinReferenceTolerance(double x, double ref) {
  const double diff = x > ref ? x - ref : ref - x;
  return diff <= 1e-9 + 1e-6 * (ref < 0 ? -ref : ref);
}

// `plain` compressed as one gzip member (zlib, best compression).
std::string Gzip(const std::string& plain);

// Scales iteration counts of the expensive property tests: GRASPD_TEST_SCALE (default 1).
double TestScale();

// False in the AddressSanitizer build (the asan preset), whose quarantine holds on to freed
// memory (256 MiB by default): there a process's RSS says nothing about leaks, and
// LeakSanitizer checks for them instead. Tests bound RSS growth only where this is true.
constexpr bool kRssShowsLeaks =
#if defined(__SANITIZE_ADDRESS__)
    false;
#else
    true;
#endif

}  // namespace graspd::testing
