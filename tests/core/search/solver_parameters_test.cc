#include "core/search/solver_parameters.h"

#include <cmath>
#include <functional>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace graspd {
namespace {

using ::testing::HasSubstr;

TEST(SolverParameters, PaperDefaultsAreValid) {
  SolverParameters p;
  EXPECT_EQ(p.contacts, 3);
  EXPECT_EQ(p.friction.mu, 1.0);
  EXPECT_EQ(p.alpha, 4.0);
  EXPECT_EQ(p.friction.cone_edges, 8);
  EXPECT_EQ(p.coarsening_steps, 4);
  EXPECT_EQ(p.top_faces, 100);
  EXPECT_EQ(p.reach_bound, 0.5);
  EXPECT_EQ(p.eta, 1);
  EXPECT_TRUE(p.adaptive);
  EXPECT_TRUE(ValidateSolverParameters(p).ok());
}

struct BadCase {
  const char* name;
  std::function<void(SolverParameters&)> mutate;
  const char* mentions;
};

TEST(SolverParameters, EachOutOfRangeValueIsNamed) {
  const double nan = std::nan("");
  const std::vector<BadCase> cases = {
      {"m=1", [](auto& p) { p.contacts = 1; }, "contacts"},
      {"m=9", [](auto& p) { p.contacts = 9; }, "contacts"},
      {"m=10^6", [](auto& p) { p.contacts = 1000000; }, "contacts"},
      {"mu<0", [](auto& p) { p.friction.mu = -0.1; }, "mu"},
      {"mu=nan", [=](auto& p) { p.friction.mu = nan; }, "mu"},
      {"k=2", [](auto& p) { p.friction.cone_edges = 2; }, "cone_edges"},
      {"r=0", [](auto& p) { p.reach_bound = 0; }, "reach_bound"},
      {"r=nan", [=](auto& p) { p.reach_bound = nan; }, "reach_bound"},
      {"r=inf", [](auto& p) { p.reach_bound = INFINITY; }, "reach_bound"},
      {"alpha=0", [](auto& p) { p.alpha = 0; }, "alpha"},
      {"u=-1", [](auto& p) { p.coarsening_steps = -1; }, "coarsening_steps"},
      {"u=21", [](auto& p) { p.coarsening_steps = 21; }, "coarsening_steps"},
      {"o=3", [](auto& p) { p.top_faces = 3; }, "top_faces"},
      {"eta=0", [](auto& p) { p.eta = 0; }, "eta"},
      {"eta=5", [](auto& p) { p.eta = 5; }, "eta"},
      {"rho=0", [](auto& p) { p.friction.torque_scale = 0; }, "torque_scale"},
      {"com=nan", [=](auto& p) { p.friction.center_of_mass.x() = nan; }, "center_of_mass"},
  };
  for (const BadCase& c : cases) {
    SolverParameters p;
    c.mutate(p);
    const absl::Status s = ValidateSolverParameters(p);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.name;
    EXPECT_THAT(std::string(s.message()), HasSubstr(c.mentions)) << c.name;
  }
}

}  // namespace
}  // namespace graspd
