// graspctl as users and scripts run it: the real binary, its exit codes and its JSON forms.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/cli/run_graspctl.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::TestDataPath;
using ::testing::HasSubstr;

using Output = ::graspd::testing::GraspctlOutput;
using ::graspd::testing::RunGraspctl;

std::string TempPath(const std::string& name) { return ::testing::TempDir() + "/" + name; }

TEST(GraspctlQuality, ReproducesEveryReferenceVectorOfBothContactModels) {
  for (const char* file : {"quality_vectors.json", "soft_finger_vectors.json"}) {
    SCOPED_TRACE(file);
    const Output out = RunGraspctl(std::string("quality ") + TestDataPath(file));
    ASSERT_EQ(out.exit_code, 0) << out.text;
    const nlohmann::json results = nlohmann::json::parse(out.text);
    const auto vectors = graspd::testing::LoadQualityVectors(file);
    ASSERT_EQ(results.size(), vectors.size());
    for (size_t i = 0; i < vectors.size(); ++i) {
      const auto& r = results[i];
      EXPECT_TRUE(graspd::testing::WithinReferenceTolerance(r["Q"], vectors[i].q)) << i;
      EXPECT_TRUE(graspd::testing::WithinReferenceTolerance(r["R"], vectors[i].reachability)) << i;
      EXPECT_TRUE(graspd::testing::WithinReferenceTolerance(r["theta"], vectors[i].theta)) << i;
      EXPECT_EQ(r["force_closed"].get<bool>(), vectors[i].force_closed) << i;
    }
  }
}

TEST(GraspctlQuality, AcceptsABareListWithDefaults) {
  const std::string path = TempPath("bare.json");
  std::ofstream(path) << R"([{"contacts": [[1,0,0],[-1,0,0],[0,1,0]],
                             "normals": [[-1,0.01,0.02],[1,0.02,0.01],[0.01,-1,0.02]]}])";
  const Output out = RunGraspctl("quality " + path);
  ASSERT_EQ(out.exit_code, 0) << out.text;
  const nlohmann::json results = nlohmann::json::parse(out.text);
  ASSERT_EQ(results.size(), 1u);
  for (const char* key : {"Q", "R", "theta", "force_closed"}) EXPECT_TRUE(results[0].contains(key));
}

TEST(GraspctlQuality, BadInputIsAClearError) {
  const std::string path = TempPath("bad.json");
  std::ofstream(path) << R"({"vectors": [{"contacts": [[1,0]], "normals": [[1,0,0]]}]})";
  const Output out = RunGraspctl("quality " + path);
  EXPECT_NE(out.exit_code, 0);
  EXPECT_THAT(out.text, HasSubstr("grasp 0"));
  EXPECT_NE(RunGraspctl("quality /nonexistent.json").exit_code, 0);

  // The parameter rules are the solver's (core's ValidateObjectiveParameters), names and ranges.
  const std::string one = R"("contacts": [[1,0,0],[-1,0,0]], "normals": [[-1,0,0],[1,0,0]])";
  for (const auto& [fields, expected] : std::vector<std::pair<std::string, std::string>>{
           {R"("k": 1000)", "cone_edges (k) = 1000"},
           {R"("mu": 1000)", "mu = 1000"},
           {R"("contact_model": "soft_finger", "gamma": 2)", "torsional_friction (gamma) = 2"},
           {R"("contact_model": "hard")", "contact_model must be"},
           {R"("gamma": 0.1)", "gamma is the torsional friction"},
           {R"("r": -1)", "reach_bound (r) = -1"},
           {R"("alpha": 1e9)", "alpha = 1e+09"}}) {
    const std::string bad = TempPath("bad_parameters.json");
    std::ofstream(bad) << "[{" << one << ", " << fields << "}]";
    const Output rejected = RunGraspctl("quality " + bad);
    EXPECT_NE(rejected.exit_code, 0) << fields;
    EXPECT_THAT(rejected.text, HasSubstr(expected)) << fields;
  }
}

TEST(GraspctlPlan, PrintsEveryLevelAndWritesTheDocumentedJson) {
  const std::string json_path = TempPath("plan.json");
  const Output out = RunGraspctl("plan " + TestDataPath("meshes/spot.obj") +
                                 " --r 0.3 --seed 2 --restarts 2 --json " + json_path);
  ASSERT_EQ(out.exit_code, 0) << out.text;
  std::ifstream in(json_path);
  const nlohmann::json plan = nlohmann::json::parse(in);
  const int levels = static_cast<int>(plan["mesh"]["level_faces"].size());
  EXPECT_GE(levels, 2);
  for (int l = 0; l < levels; ++l) {
    EXPECT_THAT(out.text,
                HasSubstr("level " + std::to_string(l) + "/" + std::to_string(levels - 1)));
  }
  ASSERT_EQ(plan["levels"].size(), static_cast<size_t>(levels));
  EXPECT_EQ(plan["levels"][0]["level"], levels - 1);
  for (const auto& level : plan["levels"]) {
    for (const char* key :
         {"faces", "grasp_faces", "Q", "R", "theta", "steps", "evaluations", "seconds", "path"}) {
      EXPECT_TRUE(level.contains(key)) << key;
    }
  }
  const auto& final_grasp = plan["final"];
  for (const char* key : {"faces", "contacts", "normals", "contacts_original", "Q", "R", "theta",
                          "force_closed", "evaluations", "seconds"}) {
    EXPECT_TRUE(final_grasp.contains(key)) << key;
  }
  // Strict reach: the answer is the last climb's end when that is reachable, else the best
  // reachable grasp the run evaluated (with the edge collapser's levels, this run's climbs end
  // at R = 0.3007, just beyond r).
  const auto& last_level = plan["levels"].back();
  EXPECT_LE(final_grasp["R"].get<double>(), 0.3);
  EXPECT_TRUE(final_grasp["reachable"].get<bool>());
  if (last_level["R"].get<double>() <= 0.3) {
    EXPECT_EQ(final_grasp["faces"], last_level["grasp_faces"]);
  } else {
    EXPECT_NE(final_grasp["faces"], last_level["grasp_faces"]);
  }
  EXPECT_EQ(plan["runs"].size(), 2u);
  EXPECT_EQ(plan["parameters"]["r"], 0.3);
  // The best run really is the best.
  for (const auto& run : plan["runs"]) {
    EXPECT_LE(run["final"]["theta"].get<double>(), final_grasp["theta"].get<double>());
  }
}

TEST(GraspctlPlan, RejectsBadParametersWithTheirNames) {
  const std::string mesh = TestDataPath("meshes/spot.obj");
  Output out = RunGraspctl("plan " + mesh + " --contacts 1");
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_THAT(out.text, HasSubstr("contacts"));
  out = RunGraspctl("plan " + mesh + " --mu -1");
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_THAT(out.text, HasSubstr("mu"));
  out = RunGraspctl("plan " + mesh + " --r abc");
  EXPECT_THAT(out.text, HasSubstr("--r expects a number"));
  out = RunGraspctl("plan " + mesh + " --bogus 1");
  EXPECT_THAT(out.text, HasSubstr("unknown flag --bogus"));
  out = RunGraspctl("plan /nonexistent.obj");
  EXPECT_NE(out.exit_code, 0);
  EXPECT_THAT(out.text, HasSubstr("cannot open"));
}

TEST(GraspctlPlan, TwoSoftFingersPlanAPinchAndTheJsonSaysSo) {
  const std::string json_path = TempPath("pinch.json");
  const Output out =
      RunGraspctl("plan " + TestDataPath("meshes/spot.obj") +
                  " --contacts 2 --contact-model soft --gamma 0.05 --seed 1 --json " + json_path);
  ASSERT_EQ(out.exit_code, 0) << out.text;
  EXPECT_THAT(out.text, HasSubstr(" force-closed"));
  std::ifstream in(json_path);
  const nlohmann::json plan = nlohmann::json::parse(in);
  EXPECT_EQ(plan["parameters"]["contact_model"], "soft_finger");
  EXPECT_EQ(plan["parameters"]["gamma"], 0.05);
  EXPECT_EQ(plan["final"]["faces"].size(), 2u);
  EXPECT_TRUE(plan["final"]["force_closed"].get<bool>());

  const std::string mesh = TestDataPath("meshes/spot.obj");
  Output bad = RunGraspctl("plan " + mesh + " --contact-model hard");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.text, HasSubstr("--contact-model must be point or soft"));
  bad = RunGraspctl("plan " + mesh + " --gamma 0.1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.text, HasSubstr("add --contact-model soft"));
  bad = RunGraspctl("plan " + mesh + " --contact-model soft --gamma 3");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.text, HasSubstr("from 0 to 1"));
}

// Issue 12: --certify prints the bound as it tightens and the gap, and writes "optimality".
TEST(GraspctlPlan, CertifyPrintsTheTighteningBoundAndTheGapAndTheJsonHasThem) {
  const std::string json_path = TempPath("certified.json");
  const std::string mesh = TestDataPath("meshes/spot.obj");
  const Output out =
      RunGraspctl("plan " + mesh + " --r 0.133 --seed 1 --certify-nodes 3000 --json " + json_path);
  ASSERT_EQ(out.exit_code, 0) << out.text;
  EXPECT_THAT(out.text, HasSubstr("bound: Q <= "));
  EXPECT_THAT(out.text, ::testing::ContainsRegex(
                            "optimality: (gap <= [0-9.]+ %|certified optimal) \\(bound "));
  std::ifstream in(json_path);
  const nlohmann::json plan = nlohmann::json::parse(in);
  ASSERT_TRUE(plan.contains("optimality")) << plan.dump();
  const nlohmann::json& o = plan["optimality"];
  EXPECT_EQ(o["nodes_asked"], 3000);
  EXPECT_LE(o["nodes"].get<int64_t>(), 3000 + 64) << o;  // the budget, checked per batch
  EXPECT_GE(o["upper_bound"].get<double>(), plan["final"]["Q"].get<double>()) << o;
  EXPECT_GE(o["gap"].get<double>(), 0.0);
  EXPECT_LE(o["gap"].get<double>(), 1.0);
  // Without the flag there is no certificate.
  const Output plain = RunGraspctl("plan " + mesh + " --r 0.133 --seed 1");
  EXPECT_THAT(plain.text, ::testing::Not(HasSubstr("optimality")));
  // Budgets out of range name their flag.
  for (const char* bad : {"--certify-seconds 9999", "--certify-seconds -1", "--certify-nodes -5"}) {
    const Output refused = RunGraspctl("plan " + mesh + " " + bad);
    EXPECT_EQ(refused.exit_code, 2) << bad;
    EXPECT_THAT(refused.text, HasSubstr(std::string(bad).substr(2, 14))) << refused.text;
  }
}

TEST(GraspctlHelp, EverySubcommandPrintsTheUsage) {
  for (const char* command :
       {"plan", "sample", "quality", "view", "upload", "evaluate", "info", "health", "stats"}) {
    const Output out = RunGraspctl(std::string(command) + " --help");
    EXPECT_EQ(out.exit_code, 0) << command << ": " << out.text;
    EXPECT_THAT(out.text, HasSubstr("usage (in-process):")) << command;
    EXPECT_THAT(out.text, HasSubstr("--contact-model")) << command;
  }
}

TEST(GraspctlPlan, SaysWhenTheMeshWasRepaired) {
  // The bundled cube with every face's winding reversed: inside out.
  std::ifstream in(TestDataPath("meshes/cube.obj"));
  const std::string path = TempPath("inside_out_cube.obj");
  std::ofstream out(path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("f ", 0) == 0) {
      std::istringstream fields(line.substr(2));
      std::string a, b, c;
      fields >> a >> b >> c;
      line = "f " + a + " " + c + " " + b;
    }
    out << line << "\n";
  }
  out.close();
  const Output result = RunGraspctl("plan " + path + " --seed 1");
  EXPECT_EQ(result.exit_code, 0) << result.text;
  EXPECT_THAT(result.text, HasSubstr("inside out"));
}

TEST(GraspctlSample, WritesTheFinalGraspShape) {
  const std::string json_path = TempPath("sample.json");
  const Output out = RunGraspctl("sample " + TestDataPath("meshes/spot.obj") +
                                 " --samples 500 --r 0.4 --json " + json_path);
  ASSERT_EQ(out.exit_code, 0) << out.text;
  std::ifstream in(json_path);
  const nlohmann::json sample = nlohmann::json::parse(in);
  EXPECT_EQ(sample["reachable_samples"], 500);
  EXPECT_LE(sample["final"]["R"].get<double>(), 0.4);
  EXPECT_EQ(sample["final"]["faces"].size(), 3u);
}

}  // namespace
}  // namespace graspd
