// tests/data/best_known.json, the best-known answers (bench/best_known.cc wrote it): every
// bundled mesh and bound is there, and each grasp is what the file says it is: reachable, with
// the Q the file gives by the fast evaluator (in the planner's scoring order) and by the qhull
// oracle.
#include <algorithm>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/quality/contact_wrenches.h"
#include "core/quality/objective.h"
#include "core/quality/qhull_quality.h"
#include "core/search/solver_parameters.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/core/search/search_test_support.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::BundledHierarchy;
using ::graspd::testing::ReadFileOrDie;
using ::graspd::testing::TestDataPath;
using ::graspd::testing::WithinReferenceTolerance;

nlohmann::json BestKnown() {
  return nlohmann::json::parse(ReadFileOrDie(TestDataPath("best_known.json")));
}

TEST(BestKnown, CoversEveryBundledMeshAndBound) {
  const nlohmann::json doc = BestKnown();
  ASSERT_TRUE(doc.contains("command"));
  EXPECT_NE(doc["command"].get<std::string>().find("best_known"), std::string::npos);
  std::set<std::pair<std::string, double>> have;
  for (const nlohmann::json& e : doc["entries"]) {
    have.insert({e["mesh"].get<std::string>(), e["r"].get<double>()});
  }
  for (const char* mesh : {"stanford-bunny.obj", "fandisk.obj", "spot.obj", "homer.obj"}) {
    for (double r : {0.133, 0.5}) {
      EXPECT_TRUE(have.count({mesh, r})) << mesh << " at r = " << r << " is missing";
    }
  }
}

TEST(BestKnown, EveryGraspIsReachableWithItsQ) {
  const nlohmann::json doc = BestKnown();  // a named copy: the loop must not outlive it
  int checked = 0;
  for (const nlohmann::json& e : doc["entries"]) {
    ++checked;
    const std::string mesh = e["mesh"].get<std::string>();
    SCOPED_TRACE(mesh + " at r = " + std::to_string(e["r"].get<double>()));
    SolverParameters params;
    params.reach_bound = e["r"].get<double>();
    params.contacts = e["contacts"].get<int>();
    params.friction.mu = e["mu"].get<double>();
    params.friction.cone_edges = e["cone_edges"].get<int>();
    ASSERT_TRUE(ValidateSolverParameters(params).ok());

    std::vector<int32_t> faces = e["faces"].get<std::vector<int32_t>>();
    ASSERT_EQ(static_cast<int>(faces.size()), params.contacts);
    // The planner scores a grasp's contacts in ascending face order; so does this test, so the
    // fast evaluator's Q is the planner's to the last bit.
    std::sort(faces.begin(), faces.end());
    EXPECT_EQ(std::adjacent_find(faces.begin(), faces.end()), faces.end()) << "repeated face";
    const ContactSurface& surface = BundledHierarchy(mesh).level(0).contacts;
    std::vector<Vec3> contacts, normals;
    for (int32_t f : faces) {
      ASSERT_GE(f, 0);
      ASSERT_LT(f, surface.num_faces());
      ASSERT_TRUE(surface.usable(f));
      contacts.push_back(surface.midpoint(f));
      normals.push_back(surface.inward_normal(f));
    }
    const double q = e["q"].get<double>();
    const GraspMetrics metrics =
        EvaluateGraspMetrics(contacts, normals, params.friction, params.reach_bound, params.alpha);
    EXPECT_EQ(metrics.q, q);
    EXPECT_EQ(metrics.reachability, e["reachability"].get<double>());
    EXPECT_LE(metrics.reachability, params.reach_bound);
    EXPECT_GT(q, 0.0);
    const QhullQualityResult oracle =
        QhullQuality(GraspWrenches(contacts, normals, params.friction));
    EXPECT_TRUE(WithinReferenceTolerance(oracle.q, q)) << oracle.q << " vs " << q;
  }
  EXPECT_EQ(checked, 8);
}

}  // namespace
}  // namespace graspd
