// graspctl batch as a user runs it: a folder mixing good and broken meshes on a real graspd and
// in-process, a manifest with per-mesh overrides and bad rows, a rerun that re-plans nothing,
// a crash's cut-short last line, a server killed and restarted mid-batch, and Ctrl-C.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "client/graspd_client/mesh_source.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/cli/run_graspctl.h"
#include "tests/graspd_process.h"
#include "tests/test_support.h"

extern char** environ;

namespace graspd {
namespace {

namespace fs = std::filesystem;
using ::graspd::testing::GraspdProcess;
using ::graspd::testing::RunGraspctl;
using ::graspd::testing::TestDataPath;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("batch_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

void WriteFile(const std::string& path, const std::string& bytes) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<std::string> Lines(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<nlohmann::json> Rows(const std::string& path) {
  std::vector<nlohmann::json> rows;
  for (const std::string& line : Lines(path)) rows.push_back(nlohmann::json::parse(line));
  return rows;
}

// `j` without wall times and the fields named in `drop` (at any depth).
nlohmann::json WithoutTimes(nlohmann::json j, const std::vector<std::string>& drop = {}) {
  if (j.is_object()) {
    j.erase("seconds");
    j.erase("build_seconds");
    for (const std::string& d : drop) j.erase(d);
    for (auto& [key, value] : j.items()) value = WithoutTimes(value, drop);
  } else if (j.is_array()) {
    for (auto& value : j) value = WithoutTimes(value, drop);
  }
  return j;
}

// Good meshes (copies of bundled ones) and broken ones: a truncated OBJ, an empty file, bytes
// that are no mesh. The names of the broken ones start with "broken".
struct MixedFolder {
  std::string dir;
  std::vector<std::string> good, broken;
};

MixedFolder MakeMixedFolder(const std::string& name) {
  MixedFolder f{.dir = FreshDir(name)};
  fs::copy_file(TestDataPath("meshes/cube.obj"), f.dir + "/cube.obj");
  fs::create_directories(f.dir + "/sub");
  fs::copy_file(TestDataPath("meshes/spot.obj"), f.dir + "/sub/spot.obj");
  fs::copy_file(TestDataPath("meshes/cube.obj"), f.dir + "/sub/cube-copy.OBJ");
  const std::string spot = ReadFile(TestDataPath("meshes/spot.obj"));
  WriteFile(f.dir + "/broken-truncated.obj", spot.substr(0, 20000));  // vertices, no faces
  WriteFile(f.dir + "/sub/broken-empty.stl", "");
  WriteFile(f.dir + "/sub/broken-noise.ply",
            std::string("\x89PNG\r\n\x1a\n not a mesh at all", 27));
  WriteFile(f.dir + "/notes.txt", "not listed: not a mesh extension");
  f.good = {f.dir + "/cube.obj", f.dir + "/sub/cube-copy.OBJ", f.dir + "/sub/spot.obj"};
  f.broken = {f.dir + "/broken-truncated.obj", f.dir + "/sub/broken-empty.stl",
              f.dir + "/sub/broken-noise.ply"};
  return f;
}

std::string Sha256Of(const std::string& path) {
  absl::StatusOr<client::MeshSource> mesh = client::MeshSource::FromFile(path);
  return mesh.ok() ? mesh->id() : "";
}

// Rows by mesh path; fails the test on a mesh with more than one row.
std::map<std::string, nlohmann::json> ByMesh(const std::vector<nlohmann::json>& rows) {
  std::map<std::string, nlohmann::json> by_mesh;
  for (const nlohmann::json& row : rows) {
    EXPECT_TRUE(by_mesh.emplace(row["mesh"].get<std::string>(), row).second)
        << "two rows for " << row["mesh"];
  }
  return by_mesh;
}

// Checks one row per mesh of `folder`: results for the good ones (the JSON of `graspctl plan
// --json`, the mesh's SHA-256), INVALID_ARGUMENT error rows for the broken ones.
void ExpectOneRowPerMesh(const MixedFolder& folder, const std::string& out,
                         const std::string& server) {
  const std::vector<nlohmann::json> rows = Rows(out);
  ASSERT_EQ(rows.size(), folder.good.size() + folder.broken.size()) << ReadFile(out);
  std::map<std::string, nlohmann::json> by_mesh = ByMesh(rows);
  for (const std::string& mesh : folder.good) {
    SCOPED_TRACE(mesh);
    ASSERT_TRUE(by_mesh.count(mesh));
    const nlohmann::json& row = by_mesh[mesh];
    EXPECT_FALSE(row.contains("error")) << row["error"];
    ASSERT_TRUE(row.contains("result"));
    EXPECT_EQ(row["mesh_id"], Sha256Of(mesh));
    EXPECT_EQ(row["server"], server);
    EXPECT_EQ(row["parameters"]["r"], 0.3);
    EXPECT_EQ(row["parameters"]["seed"], 3);
    EXPECT_GT(row["seconds"].get<double>(), 0.0);
    EXPECT_EQ(row["result"]["mesh"]["file"], mesh);
    EXPECT_EQ(row["result"]["final"]["faces"].size(), 3u);
  }
  for (const std::string& mesh : folder.broken) {
    SCOPED_TRACE(mesh);
    ASSERT_TRUE(by_mesh.count(mesh));
    const nlohmann::json& row = by_mesh[mesh];
    EXPECT_FALSE(row.contains("result"));
    ASSERT_TRUE(row.contains("error"));
    EXPECT_EQ(row["error"]["code"], "INVALID_ARGUMENT") << row["error"];
    EXPECT_FALSE(row["error"]["message"].get<std::string>().empty());
    EXPECT_EQ(row["mesh_id"], Sha256Of(mesh));
  }
  EXPECT_FALSE(by_mesh.count(folder.dir + "/notes.txt"));
}

// The result rows of `out` equal `graspctl plan MESH --json` in-process (but for wall times and
// a server's "service" object): batch writes the same JSON as plan.
void ExpectResultsAsPlanJson(const std::string& out, const std::string& flags) {
  for (const nlohmann::json& row : Rows(out)) {
    if (!row.contains("result")) continue;
    const std::string mesh = row["mesh"];
    const std::string json = FreshDir("plan_json") + "/plan.json";
    const auto plan = RunGraspctl("plan " + mesh + " " + flags + " --json " + json);
    ASSERT_EQ(plan.exit_code, 0) << plan.text;
    EXPECT_EQ(WithoutTimes(row["result"], {"service"}),
              WithoutTimes(nlohmann::json::parse(ReadFile(json))))
        << mesh;
  }
}

// graspctl started in the background (stdout and stderr to `log`), for signals mid-run.
class BackgroundGraspctl {
 public:
  BackgroundGraspctl(const std::vector<std::string>& args, const std::string& log) : log_(log) {
    std::vector<std::string> argv_strings = {GRASPCTL_PATH};
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : argv_strings) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~BackgroundGraspctl() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  void Signal(int signal) const { kill(pid_, signal); }
  // The exit code (≤ `timeout`), or -1.
  int Wait(std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }
  std::string Log() const { return ReadFile(log_); }

 private:
  pid_t pid_ = -1;
  std::string log_;
};

// Waits (≤ 60 s) until `path` has at least `rows` complete lines.
bool WaitForRows(const std::string& path, size_t rows) {
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < deadline) {
    const std::string text = ReadFile(path);
    if (static_cast<size_t>(std::count(text.begin(), text.end(), '\n')) >= rows) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// A manifest of `seeds` plans of spot.obj (seeds 1..N), `restarts` each.
std::string SeedManifest(const std::string& dir, int seeds, int restarts) {
  fs::copy_file(TestDataPath("meshes/spot.obj"), dir + "/spot.obj");
  std::string text;
  for (int s = 1; s <= seeds; ++s) {
    text +=
        nlohmann::json({{"mesh", "spot.obj"}, {"seed", s}, {"restarts", restarts}}).dump() + "\n";
  }
  WriteFile(dir + "/manifest.jsonl", text);
  return dir + "/manifest.jsonl";
}

class GraspctlBatchTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(server_.Start({"--workers", "2"})); }
  GraspdProcess server_;
};

TEST_F(GraspctlBatchTest, MixedFolderOnAServerGivesOneRowPerMeshAndARerunPlansNothing) {
  const MixedFolder folder = MakeMixedFolder("server");
  const std::string out = FreshDir("server_results") + "/results.jsonl";
  const std::string command = "batch " + folder.dir + " --out " + out + " --server " +
                              server_.address() + " --r 0.3 --seed 3";
  const auto first = RunGraspctl(command);
  EXPECT_EQ(first.exit_code, 1) << first.text;  // some meshes failed
  EXPECT_THAT(first.text, HasSubstr("3 planned, 3 failed, 0 skipped"));
  EXPECT_THAT(first.text, HasSubstr("broken-noise.ply: INVALID_ARGUMENT"));
  ExpectOneRowPerMesh(folder, out, server_.address());
  ExpectResultsAsPlanJson(out, "--r 0.3 --seed 3");

  // The rerun plans nothing that has a result; the broken meshes are tried again.
  const std::vector<std::string> before = Lines(out);
  const auto second = RunGraspctl(command);
  EXPECT_EQ(second.exit_code, 1) << second.text;
  EXPECT_THAT(second.text, HasSubstr("0 planned, 3 failed, 3 skipped"));
  const std::vector<std::string> after = Lines(out);
  ASSERT_EQ(after.size(), before.size() + folder.broken.size());
  for (size_t i = 0; i < before.size(); ++i) EXPECT_EQ(after[i], before[i]) << "row " << i;
  for (size_t i = before.size(); i < after.size(); ++i) {
    const nlohmann::json row = nlohmann::json::parse(after[i]);
    EXPECT_EQ(row["error"]["code"], "INVALID_ARGUMENT") << after[i];
  }
  // Other parameters are other plans: nothing skipped.
  const auto other = RunGraspctl(command + " --contacts 4");
  EXPECT_THAT(other.text, HasSubstr("3 planned, 3 failed, 0 skipped"));
}

TEST(GraspctlBatchInProcessTest, MixedFolderInProcessGivesThePlanJsonOfEachMesh) {
  const MixedFolder folder = MakeMixedFolder("in_process");
  const std::string out = FreshDir("in_process_results") + "/results.jsonl";
  const auto run =
      RunGraspctl("batch " + folder.dir + " --out " + out + " --r 0.3 --seed 3 --concurrency 2");
  EXPECT_EQ(run.exit_code, 1) << run.text;
  ExpectOneRowPerMesh(folder, out, "in-process");
  ExpectResultsAsPlanJson(out, "--r 0.3 --seed 3");
  // Only good meshes: exit 0, and the rerun skips all of them.
  for (const std::string& broken : folder.broken) fs::remove(broken);
  const std::string good_out = FreshDir("in_process_good") + "/results.jsonl";
  const std::string command = "batch " + folder.dir + " --out " + good_out + " --r 0.3 --seed 3";
  const auto good = RunGraspctl(command);
  EXPECT_EQ(good.exit_code, 0) << good.text;
  const auto again = RunGraspctl(command);
  EXPECT_EQ(again.exit_code, 0) << again.text;
  EXPECT_THAT(again.text, HasSubstr("0 planned, 0 failed, 3 skipped"));
}

TEST(GraspctlBatchInProcessTest, AManifestOverridesParametersPerMeshAndBadRowsAreErrorRows) {
  const std::string dir = FreshDir("manifest");
  fs::copy_file(TestDataPath("meshes/cube.obj"), dir + "/cube.obj");
  fs::create_directories(dir + "/lists");
  WriteFile(dir + "/lists/m.jsonl",
            "{\"mesh\": \"../cube.obj\", \"r\": 0.4, \"seed\": 9, \"contacts\": 4}\n"
            "{\"mesh\": \"../cube.obj\", \"contact_model\": \"soft\", \"contacts\": 2}\n"
            "{\"mesh\": \"../cube.obj\", \"radius\": 0.4}\n"
            "{\"mesh\": \"../cube.obj\", \"contacts\": 99}\n"
            "{\"mesh\": \"../missing.obj\"}\n");
  const std::string out = dir + "/out.jsonl";
  const auto run = RunGraspctl("batch --manifest " + dir + "/lists/m.jsonl --out " + out);
  EXPECT_EQ(run.exit_code, 1) << run.text;
  std::map<int, nlohmann::json> by_line;
  for (const nlohmann::json& row : Rows(out)) by_line[row["manifest_line"].get<int>()] = row;
  ASSERT_EQ(by_line.size(), 5u) << ReadFile(out);
  const std::string cube = (fs::path(dir) / "cube.obj").lexically_normal().string();
  EXPECT_EQ(by_line[1]["mesh"], cube);
  EXPECT_EQ(by_line[1]["parameters"]["r"], 0.4);
  EXPECT_EQ(by_line[1]["parameters"]["seed"], 9);
  EXPECT_EQ(by_line[1]["result"]["final"]["faces"].size(), 4u);
  EXPECT_EQ(by_line[2]["parameters"]["contact_model"], "soft_finger");
  EXPECT_EQ(by_line[2]["result"]["final"]["faces"].size(), 2u);
  EXPECT_EQ(by_line[3]["error"]["code"], "INVALID_ARGUMENT");
  EXPECT_THAT(by_line[3]["error"]["message"].get<std::string>(),
              HasSubstr("line 3: unknown key \"radius\""));
  EXPECT_EQ(by_line[4]["error"]["code"], "INVALID_ARGUMENT");
  EXPECT_THAT(by_line[4]["error"]["message"].get<std::string>(), HasSubstr("contacts"));
  EXPECT_EQ(by_line[5]["error"]["code"], "NOT_FOUND");
  EXPECT_THAT(by_line[5]["error"]["message"].get<std::string>(), HasSubstr("missing.obj"));
}

// Issue 12: a batch certifies its answers as graspctl plan --certify does, in process and on a
// server alike (a node budget is deterministic: both give the same bound).
void WriteCertifyManifest(const std::string& dir) {
  fs::copy_file(TestDataPath("meshes/spot.obj"), dir + "/spot.obj");
  WriteFile(dir + "/m.jsonl",
            "{\"mesh\": \"spot.obj\", \"r\": 0.133, \"seed\": 1, \"certify_nodes\": 3000}\n"
            "{\"mesh\": \"spot.obj\", \"r\": 0.133, \"seed\": 1}\n"
            "{\"mesh\": \"spot.obj\", \"certify\": \"yes\"}\n");
}

void ExpectCertifiedRows(const std::string& out, double* bound) {
  std::map<int, nlohmann::json> by_line;
  for (const nlohmann::json& row : Rows(out)) by_line[row["manifest_line"].get<int>()] = row;
  ASSERT_EQ(by_line.size(), 3u) << ReadFile(out);
  const nlohmann::json& certified = by_line[1]["result"];
  ASSERT_TRUE(certified.contains("optimality")) << by_line[1];
  const nlohmann::json& o = certified["optimality"];
  const double q = certified["final"]["Q"].get<double>();
  EXPECT_GE(o["upper_bound"].get<double>(), q) << o;
  EXPECT_GE(o["gap"].get<double>(), 0.0) << o;
  EXPECT_LE(o["gap"].get<double>(), 1.0) << o;
  EXPECT_EQ(by_line[1]["parameters"]["certify"]["nodes"], 3000);
  *bound = o["upper_bound"].get<double>();
  EXPECT_FALSE(by_line[2]["result"].contains("optimality")) << by_line[2];
  EXPECT_EQ(by_line[3]["error"]["code"], "INVALID_ARGUMENT");
  EXPECT_THAT(by_line[3]["error"]["message"].get<std::string>(), HasSubstr("certify"));
}

TEST_F(GraspctlBatchTest, ACertifiedBatchGivesTheSameBoundOnAServerAndInProcess) {
  const std::string dir = FreshDir("certify");
  WriteCertifyManifest(dir);
  const auto local = RunGraspctl("batch --manifest " + dir + "/m.jsonl --out " + dir + "/l.jsonl");
  EXPECT_EQ(local.exit_code, 1) << local.text;  // the bad row
  const auto served = RunGraspctl("batch --manifest " + dir + "/m.jsonl --out " + dir +
                                  "/s.jsonl --server " + server_.address());
  EXPECT_EQ(served.exit_code, 1) << served.text;
  double local_bound = 0.0, served_bound = 0.0;
  ExpectCertifiedRows(dir + "/l.jsonl", &local_bound);
  ExpectCertifiedRows(dir + "/s.jsonl", &served_bound);
  EXPECT_EQ(local_bound, served_bound);
}

TEST(GraspctlBatchInProcessTest, ALastLineCutShortByACrashIsReplannedAndRewritten) {
  const std::string dir = FreshDir("truncated");
  const std::string manifest = SeedManifest(dir, 3, 1);
  const std::string out = dir + "/out.jsonl";
  const std::string command = "batch --manifest " + manifest + " --out " + out + " --r 0.3";
  ASSERT_EQ(RunGraspctl(command).exit_code, 0);
  const std::vector<std::string> rows = Lines(out);
  ASSERT_EQ(rows.size(), 3u);
  // A crash mid-write: the last row is half there.
  WriteFile(out, rows[0] + "\n" + rows[1] + "\n" + rows[2].substr(0, rows[2].size() / 2));
  const auto rerun = RunGraspctl(command);
  EXPECT_EQ(rerun.exit_code, 0) << rerun.text;
  EXPECT_THAT(rerun.text, HasSubstr("cut short"));
  EXPECT_THAT(rerun.text, HasSubstr("1 planned, 0 failed, 2 skipped"));
  const std::vector<std::string> repaired = Lines(out);
  ASSERT_EQ(repaired.size(), 3u);
  EXPECT_EQ(repaired[0], rows[0]);
  EXPECT_EQ(repaired[1], rows[1]);
  EXPECT_EQ(WithoutTimes(nlohmann::json::parse(repaired[2])),
            WithoutTimes(nlohmann::json::parse(rows[2])));
}

TEST(GraspctlBatchInProcessTest, UsageErrorsExitTwoAndHelpDocumentsTheCommand) {
  const std::string dir = FreshDir("usage");
  EXPECT_EQ(RunGraspctl("batch " + dir).exit_code, 2);                     // no --out
  EXPECT_EQ(RunGraspctl("batch --out " + dir + "/o.jsonl").exit_code, 2);  // nothing to plan
  EXPECT_EQ(RunGraspctl("batch " + dir + "/nope --out " + dir + "/o.jsonl").exit_code, 2);
  EXPECT_EQ(
      RunGraspctl("batch " + dir + " --manifest " + dir + "/m.jsonl --out " + dir + "/o").exit_code,
      2);
  EXPECT_EQ(RunGraspctl("batch " + dir + " --out " + dir + "/o.jsonl --contacts 1").exit_code, 2);
  EXPECT_EQ(RunGraspctl("batch " + dir + " --out " + dir + "/o.jsonl --concurrency 0").exit_code,
            2);
  EXPECT_EQ(RunGraspctl("batch " + dir + " --out " + dir + "/o.jsonl --json x").exit_code, 2);
  // No server answers: said at once, before any mesh pays its retries.
  const auto no_server =
      RunGraspctl("batch " + dir + " --out " + dir + "/o.jsonl --server 127.0.0.1:1");
  EXPECT_EQ(no_server.exit_code, 1) << no_server.text;
  EXPECT_THAT(no_server.text, HasSubstr("no server is serving"));
  const auto help = RunGraspctl("batch --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* words :
       {"--manifest", "--server A,B,C", "--concurrency", "--progress-every",
        "error rows are planned again", "RESOURCE_EXHAUSTED", "Ctrl-C", "Exit code", "130"}) {
    EXPECT_THAT(help.text, HasSubstr(words));
  }
}

TEST_F(GraspctlBatchTest, AServerKilledAndRestartedMidBatchStillPlansEveryMesh) {
  const std::string dir = FreshDir("restart");
  const std::string manifest = SeedManifest(dir, 16, 2);
  const std::string out = dir + "/out.jsonl";
  BackgroundGraspctl batch({"batch", "--manifest", manifest, "--out", out, "--server",
                            server_.address(), "--r", "0.3", "--progress-every", "0.5"},
                           dir + "/batch.log");
  ASSERT_TRUE(batch.started());
  ASSERT_TRUE(WaitForRows(out, 2)) << batch.Log();
  const int port = server_.port();
  server_.Kill();  // SIGKILL: plans in flight are lost with it
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_TRUE(server_.Start({"--workers", "2", "--address", "127.0.0.1:" + std::to_string(port)}));
  ASSERT_EQ(server_.port(), port);
  const int exit_code = batch.Wait(std::chrono::seconds(120));
  const std::string log = batch.Log();
  EXPECT_EQ(exit_code, 0) << log;
  EXPECT_THAT(log, HasSubstr("16 planned, 0 failed"));
  std::map<int, int> rows_per_seed;
  int retried = 0;
  for (const nlohmann::json& row : Rows(out)) {
    EXPECT_TRUE(row.contains("result")) << row.dump();
    ++rows_per_seed[row["parameters"]["seed"].get<int>()];
    if (row["attempts"].get<int>() > 1) ++retried;
  }
  ASSERT_EQ(rows_per_seed.size(), 16u) << ReadFile(out);
  for (const auto& [seed, rows] : rows_per_seed) EXPECT_EQ(rows, 1) << "seed " << seed;
  EXPECT_GE(retried, 1) << "no plan was in flight at the kill: the test proved nothing";
}

TEST_F(GraspctlBatchTest, RoundRobinOverTwoServersAndARetryOnTheOtherWhenOneIsDown) {
  GraspdProcess second;
  ASSERT_TRUE(second.Start({"--workers", "1"}));
  const std::string dir = FreshDir("two_servers");
  const std::string manifest = SeedManifest(dir, 6, 1);
  const std::string out = dir + "/out.jsonl";
  const std::string servers = server_.address() + "," + second.address();
  const auto run = RunGraspctl("batch --manifest " + manifest + " --out " + out + " --server " +
                               servers + " --r 0.3");
  EXPECT_EQ(run.exit_code, 0) << run.text;
  std::map<std::string, int> per_server;
  for (const nlohmann::json& row : Rows(out)) ++per_server[row["server"].get<std::string>()];
  EXPECT_EQ(per_server[server_.address()], 3);
  EXPECT_EQ(per_server[second.address()], 3);

  // One of the two is gone: every plan still ends on the other.
  second.Kill();
  const std::string out2 = dir + "/out2.jsonl";
  const auto degraded = RunGraspctl("batch --manifest " + manifest + " --out " + out2 +
                                    " --server " + servers + " --r 0.3 --seed 1");
  EXPECT_EQ(degraded.exit_code, 0) << degraded.text;
  const std::vector<nlohmann::json> rows = Rows(out2);
  EXPECT_EQ(rows.size(), 6u);
  for (const nlohmann::json& row : rows) EXPECT_EQ(row["server"], server_.address()) << row.dump();
}

TEST_F(GraspctlBatchTest, CtrlCWaitsForThePlansInFlightWritesThemAndARerunFinishes) {
  const std::string dir = FreshDir("interrupt");
  const std::string manifest = SeedManifest(dir, 30, 2);
  const std::string out = dir + "/out.jsonl";
  const std::vector<std::string> args = {"batch",    "--manifest",      manifest, "--out", out,
                                         "--server", server_.address(), "--r",    "0.3"};
  BackgroundGraspctl batch(args, dir + "/batch.log");
  ASSERT_TRUE(batch.started());
  ASSERT_TRUE(WaitForRows(out, 1)) << batch.Log();
  batch.Signal(SIGINT);
  const int exit_code = batch.Wait(std::chrono::seconds(60));
  const std::string log = batch.Log();
  EXPECT_EQ(exit_code, 130) << log;
  EXPECT_THAT(log, HasSubstr("stopping"));
  EXPECT_THAT(log, HasSubstr("not started"));
  const std::vector<nlohmann::json> rows = Rows(out);  // every line whole JSON
  EXPECT_GE(rows.size(), 1u);
  EXPECT_LT(rows.size(), 30u) << "the batch ended before the signal: the test proved nothing";
  for (const nlohmann::json& row : rows) EXPECT_TRUE(row.contains("result")) << row.dump();

  BackgroundGraspctl rerun(args, dir + "/rerun.log");
  EXPECT_EQ(rerun.Wait(std::chrono::seconds(120)), 0) << rerun.Log();
  EXPECT_THAT(rerun.Log(), HasSubstr(std::to_string(rows.size()) + " skipped"));
  std::map<int, int> rows_per_seed;
  for (const nlohmann::json& row : Rows(out)) ++rows_per_seed[row["parameters"]["seed"].get<int>()];
  EXPECT_EQ(rows_per_seed.size(), 30u);
  for (const auto& [seed, count] : rows_per_seed) EXPECT_EQ(count, 1) << "seed " << seed;
}

}  // namespace
}  // namespace graspd
