// The separately testable pieces of graspctl batch: listing a folder, manifest rows and their
// per-mesh overrides, the resume scan of a results file (a row cut short by a crash included),
// the retry policy, and the progress / ETA formatting.
#include <filesystem>
#include <fstream>
#include <string>

#include "client/graspctl/batch_manifest.h"
#include "client/graspctl/batch_planners.h"
#include "client/graspctl/batch_progress.h"
#include "client/graspctl/batch_results.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace graspd::cli {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A fresh, empty folder under the test's temp dir.
std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

void WriteFile(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ListMeshFolder, FindsMeshFilesRecursivelySortedAndSkipsOthers) {
  const std::string dir = FreshDir("listing");
  for (const char* name : {"b.obj", "a.PLY", "sub/c.stl", "sub/deeper/d.glb", "notes.txt",
                           "sub/e.off", "noext", "f.gltf"}) {
    WriteFile(dir + "/" + name, "x");
  }
  absl::StatusOr<std::vector<BatchInput>> inputs = ListMeshFolder(dir);
  ASSERT_TRUE(inputs.ok()) << inputs.status();
  std::vector<std::string> names;
  for (const BatchInput& in : *inputs) {
    names.push_back(fs::path(in.mesh).lexically_relative(dir).string());
    EXPECT_EQ(in.line, 0);
    EXPECT_TRUE(in.overrides.empty());
  }
  EXPECT_THAT(
      names, ElementsAre("a.PLY", "b.obj", "f.gltf", "sub/c.stl", "sub/deeper/d.glb", "sub/e.off"));
  EXPECT_EQ(ListMeshFolder(dir + "/b.obj").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ListMeshFolder(dir + "/missing").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ParseManifestRow, ResolvesRelativePathsAndTurnsKeysIntoPlanFlags) {
  absl::StatusOr<BatchInput> row = ParseManifestRow(
      R"({"mesh": "sub/m.obj", "r": 0.133, "contacts": 4, "seed": 7, "restarts": 3,
          "contact_model": "soft", "cone-edges": 12, "com": [0.1, 0, -0.5], "faces": [3, 9, 27],
          "adaptive": false, "budget": 2})",
      "/data/set");
  ASSERT_TRUE(row.ok()) << row.status();
  EXPECT_EQ(row->mesh, "/data/set/sub/m.obj");
  EXPECT_EQ(row->overrides.at("r"), "0.133");
  EXPECT_EQ(row->overrides.at("contacts"), "4");
  EXPECT_EQ(row->overrides.at("seed"), "7");
  EXPECT_EQ(row->overrides.at("restarts"), "3");
  EXPECT_EQ(row->overrides.at("contact-model"), "soft");
  EXPECT_EQ(row->overrides.at("cone-edges"), "12");
  EXPECT_EQ(row->overrides.at("com"), "0.1,0,-0.5");
  EXPECT_EQ(row->overrides.at("faces"), "3,9,27");
  EXPECT_EQ(row->overrides.at("no-adaptive"), "true");
  EXPECT_EQ(row->overrides.at("budget"), "2");
  // Absolute paths stay as they are.
  EXPECT_EQ(ParseManifestRow(R"({"mesh": "/abs/m.obj"})", "/data")->mesh, "/abs/m.obj");
}

TEST(ParseManifestRow, NamesTheKeyOfAnUnknownKeyOrABadValue) {
  const auto error = [](const std::string& line) {
    absl::StatusOr<BatchInput> row = ParseManifestRow(line, "");
    EXPECT_EQ(row.status().code(), absl::StatusCode::kInvalidArgument) << line;
    return std::string(row.status().message());
  };
  EXPECT_THAT(error(R"({"mesh": "m.obj", "radius": 0.2})"),
              HasSubstr("unknown key \"radius\" (keys: mesh, "));
  EXPECT_THAT(error(R"({"mesh": "m.obj", "r": "wide"})"), HasSubstr("\"r\" must be a number"));
  EXPECT_THAT(error(R"({"mesh": "m.obj", "contacts": 2.5})"),
              HasSubstr("\"contacts\" must be an integer"));
  EXPECT_THAT(error(R"({"mesh": "m.obj", "com": [1, 2]})"), HasSubstr("\"com\" must be a list"));
  EXPECT_THAT(error(R"({"mesh": "m.obj", "adaptive": 1})"), HasSubstr("\"adaptive\" must be"));
  EXPECT_THAT(error(R"({"r": 0.2})"), HasSubstr("\"mesh\""));
  EXPECT_THAT(error(R"({"mesh": "m.obj", )"), HasSubstr("not a JSON object"));
  EXPECT_THAT(error(R"(["m.obj"])"), HasSubstr("not a JSON object"));
}

TEST(ReadManifest, KeepsGoodRowsAndReturnsBadOnesWithTheirLine) {
  const std::string dir = FreshDir("manifest");
  WriteFile(dir + "/list.jsonl",
            "{\"mesh\": \"a.obj\"}\n\n{\"mesh\": \"b.obj\", \"seed\": -1, \"bogus\": 3}\n"
            "{\"mesh\": \"c.obj\", \"seed\": 2}\n");
  absl::StatusOr<std::vector<BatchInput>> rows = ReadManifest(dir + "/list.jsonl");
  ASSERT_TRUE(rows.ok()) << rows.status();
  ASSERT_EQ(rows->size(), 3u);
  EXPECT_TRUE((*rows)[0].error.ok());
  EXPECT_EQ((*rows)[0].mesh, dir + "/a.obj");
  EXPECT_EQ((*rows)[0].line, 1);
  EXPECT_EQ((*rows)[1].line, 3);
  EXPECT_EQ((*rows)[1].mesh, "b.obj");
  EXPECT_EQ((*rows)[1].error.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT((*rows)[1].error.message(), HasSubstr("line 3: unknown key \"bogus\""));
  EXPECT_TRUE((*rows)[2].error.ok());
  EXPECT_EQ((*rows)[2].overrides.at("seed"), "2");
  EXPECT_FALSE(ReadManifest(dir + "/missing.jsonl").ok());
}

TEST(ResolvePlanSpec, RowOverridesWinOverTheBatchFlagsAndAreValidated) {
  const PlanFlags base = {{"r", "0.3"}, {"seed", "5"}, {"no-adaptive", "true"}};
  absl::StatusOr<PlanSpec> plain = ResolvePlanSpec(base, {});
  ASSERT_TRUE(plain.ok()) << plain.status();
  EXPECT_DOUBLE_EQ(plain->params.reach_bound, 0.3);
  EXPECT_EQ(plain->options.seed, 5u);
  EXPECT_FALSE(plain->params.adaptive);
  EXPECT_EQ(plain->json["r"], 0.3);
  EXPECT_EQ(plain->json["seed"], 5);
  EXPECT_EQ(plain->json["restarts"], 1);

  absl::StatusOr<PlanSpec> row =
      ResolvePlanSpec(base, {{"r", "0.133"}, {"no-adaptive", "false"}, {"restarts", "4"}});
  ASSERT_TRUE(row.ok()) << row.status();
  EXPECT_DOUBLE_EQ(row->params.reach_bound, 0.133);
  EXPECT_TRUE(row->params.adaptive);
  EXPECT_EQ(row->options.restarts, 4);
  EXPECT_NE(row->json, plain->json);  // a different resume key

  absl::StatusOr<PlanSpec> bad = ResolvePlanSpec(base, {{"contacts", "99"}});
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("contacts"));
  EXPECT_FALSE(ResolvePlanSpec(base, {{"format", "doc"}}).ok());
  EXPECT_FALSE(ResolvePlanSpec(base, {{"gamma", "0.1"}}).ok());  // soft fingers only

  // Certification, as graspctl plan --certify takes it: a switch, or a budget implying it.
  EXPECT_FALSE(plain->certify.has_value());
  absl::StatusOr<PlanSpec> certified = ResolvePlanSpec(base, {{"certify", "true"}});
  ASSERT_TRUE(certified.ok()) << certified.status();
  ASSERT_TRUE(certified->certify.has_value());
  EXPECT_EQ(certified->certify->seconds, 1.0);  // the default budget
  absl::StatusOr<PlanSpec> nodes = ResolvePlanSpec(base, {{"certify-nodes", "500"}});
  ASSERT_TRUE(nodes.ok()) << nodes.status();
  ASSERT_TRUE(nodes->certify.has_value());
  EXPECT_EQ(nodes->certify->nodes, 500);
  EXPECT_EQ(nodes->json["certify"]["nodes"], 500);  // part of the resume key
  EXPECT_NE(nodes->json, plain->json);
  absl::StatusOr<PlanSpec> too_long = ResolvePlanSpec(base, {{"certify-seconds", "9999"}});
  EXPECT_EQ(too_long.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(too_long.status().message(), HasSubstr("certify-seconds"));
}

nlohmann::json ResultRow(const std::string& mesh, int seed) {
  return {{"mesh", mesh}, {"parameters", {{"seed", seed}, {"r", 0.133}}}, {"result", {{"Q", 1}}}};
}

TEST(ScanResults, AMissingFileIsEmpty) {
  absl::StatusOr<ResultsScan> scan = ScanResults(FreshDir("scan_none") + "/results.jsonl");
  ASSERT_TRUE(scan.ok());
  EXPECT_TRUE(scan->planned.empty());
  EXPECT_EQ(scan->keep_bytes, 0u);
  EXPECT_FALSE(scan->truncated_tail);
}

TEST(ScanResults, CountsResultRowsOnlyAsPlannedAndKeysThemByMeshAndParameters) {
  const std::string path = FreshDir("scan_rows") + "/results.jsonl";
  nlohmann::json error_row = ResultRow("b.obj", 1);
  error_row.erase("result");
  error_row["error"] = {{"code", "INVALID_ARGUMENT"}, {"message", "broken"}};
  const std::string text = JsonLine(ResultRow("a.obj", 1)) + "\n" + JsonLine(error_row) + "\n" +
                           "garbage line\n" + JsonLine(ResultRow("a.obj", 2)) + "\n";
  WriteFile(path, text);
  absl::StatusOr<ResultsScan> scan = ScanResults(path);
  ASSERT_TRUE(scan.ok());
  EXPECT_EQ(scan->result_rows, 2);
  EXPECT_EQ(scan->error_rows, 1);
  EXPECT_EQ(scan->bad_lines, 1);
  EXPECT_FALSE(scan->truncated_tail);
  EXPECT_FALSE(scan->missing_newline);
  EXPECT_EQ(scan->keep_bytes, text.size());
  EXPECT_TRUE(scan->planned.count(ResumeKey("a.obj", ResultRow("a.obj", 1)["parameters"])));
  EXPECT_TRUE(scan->planned.count(ResumeKey("a.obj", ResultRow("a.obj", 2)["parameters"])));
  EXPECT_FALSE(scan->planned.count(ResumeKey("b.obj", ResultRow("b.obj", 1)["parameters"])));
  EXPECT_FALSE(scan->planned.count(ResumeKey("a.obj", ResultRow("a.obj", 3)["parameters"])));
}

TEST(ScanResults, ATruncatedLastLineIsCutOffAndRewrittenByTheWriter) {
  const std::string path = FreshDir("scan_truncated") + "/results.jsonl";
  const std::string complete = JsonLine(ResultRow("a.obj", 1)) + "\n";
  const std::string cut = JsonLine(ResultRow("b.obj", 1));
  WriteFile(path, complete + cut.substr(0, cut.size() / 2));
  absl::StatusOr<ResultsScan> scan = ScanResults(path);
  ASSERT_TRUE(scan.ok());
  EXPECT_TRUE(scan->truncated_tail);
  EXPECT_EQ(scan->keep_bytes, complete.size());
  EXPECT_EQ(scan->planned.size(), 1u);
  EXPECT_FALSE(scan->planned.count(ResumeKey("b.obj", ResultRow("b.obj", 1)["parameters"])));
  {
    auto writer = ResultsWriter::Open(path, *scan);
    ASSERT_TRUE(writer.ok()) << writer.status();
    ASSERT_TRUE((*writer)->Append(ResultRow("b.obj", 1)).ok());
  }
  EXPECT_EQ(ReadFile(path), complete + cut + "\n");
  absl::StatusOr<ResultsScan> again = ScanResults(path);
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(again->truncated_tail);
  EXPECT_EQ(again->result_rows, 2);
}

TEST(ScanResults, ACompleteLastRowWithoutItsNewlineIsKeptAndTheNewlineAdded) {
  const std::string path = FreshDir("scan_newline") + "/results.jsonl";
  const std::string row = JsonLine(ResultRow("a.obj", 1));
  WriteFile(path, row);
  absl::StatusOr<ResultsScan> scan = ScanResults(path);
  ASSERT_TRUE(scan.ok());
  EXPECT_FALSE(scan->truncated_tail);
  EXPECT_TRUE(scan->missing_newline);
  EXPECT_EQ(scan->result_rows, 1);
  {
    auto writer = ResultsWriter::Open(path, *scan);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE((*writer)->Append(ResultRow("b.obj", 1)).ok());
  }
  EXPECT_EQ(ReadFile(path), row + "\n" + JsonLine(ResultRow("b.obj", 1)) + "\n");
}

TEST(ResultsWriter, ASecondWriterOfTheSameFileIsRefused) {
  const std::string path = FreshDir("writer_lock") + "/results.jsonl";
  auto first = ResultsWriter::Open(path, {});
  ASSERT_TRUE(first.ok());
  auto second = ResultsWriter::Open(path, {});
  EXPECT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(second.status().message(), HasSubstr("another graspctl batch"));
}

TEST(ErrorJson, NamesTheCanonicalCode) {
  EXPECT_EQ(ErrorJson(absl::InvalidArgumentError("bad mesh")),
            nlohmann::json({{"code", "INVALID_ARGUMENT"}, {"message", "bad mesh"}}));
}

TEST(RetryPolicy, RetriesOnlyWhatARetryCanFixWithBoundedDoublingBackoff) {
  EXPECT_TRUE(IsRetryable(absl::StatusCode::kUnavailable));
  EXPECT_TRUE(IsRetryable(absl::StatusCode::kResourceExhausted));
  EXPECT_FALSE(IsRetryable(absl::StatusCode::kInvalidArgument));
  EXPECT_FALSE(IsRetryable(absl::StatusCode::kFailedPrecondition));
  EXPECT_FALSE(IsRetryable(absl::StatusCode::kDeadlineExceeded));
  EXPECT_EQ(RetryBackoff(1).count(), 250);
  EXPECT_EQ(RetryBackoff(2).count(), 500);
  EXPECT_EQ(RetryBackoff(4).count(), 2000);
  EXPECT_EQ(RetryBackoff(6).count(), 8000);
  EXPECT_EQ(RetryBackoff(50).count(), 8000);
}

TEST(MeshFileCache, ReadsAFileOnceUntilItChanges) {
  const std::string path = FreshDir("file_cache") + "/m.obj";
  WriteFile(path, "v 0 0 0\n");
  MeshFileCache cache(2);
  auto first = cache.Read(path, v1::MESH_FORMAT_UNSPECIFIED);
  ASSERT_TRUE(first.ok()) << first.status();
  auto again = cache.Read(path, v1::MESH_FORMAT_UNSPECIFIED);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(first->get(), again->get());  // not read again
  WriteFile(path, "v 0 0 0\nv 1 0 0\n");
  auto changed = cache.Read(path, v1::MESH_FORMAT_UNSPECIFIED);
  ASSERT_TRUE(changed.ok());
  EXPECT_EQ((*changed)->bytes(), "v 0 0 0\nv 1 0 0\n");
  EXPECT_NE((*changed)->id(), (*first)->id());
  EXPECT_EQ(cache.Read(path + ".missing", v1::MESH_FORMAT_UNSPECIFIED).status().code(),
            absl::StatusCode::kNotFound);
}

TEST(BatchProgress, FormatsDurationsRateAndEta) {
  EXPECT_EQ(FormatDuration(0), "0s");
  EXPECT_EQ(FormatDuration(42.4), "42s");
  EXPECT_EQ(FormatDuration(185), "3m05s");
  EXPECT_EQ(FormatDuration(7380), "2h03m");
  EXPECT_EQ(FormatDuration(-1), "--");

  BatchCounts c{.total = 40, .planned = 11, .failed = 1, .skipped = 5, .elapsed_seconds = 4.0};
  EXPECT_DOUBLE_EQ(PlansPerSecond(c), 3.0);
  EXPECT_DOUBLE_EQ(EtaSeconds(c), 28.0 / 3.0);
  EXPECT_EQ(ProgressLine(c), "batch: 12/40 finished (1 failed), 3.00 plans/s, elapsed 4s, ETA 9s");
  EXPECT_EQ(SummaryLine(c),
            "batch: 11 planned, 1 failed, 5 skipped (already in the results), 28 not started; "
            "wall 4.0 s, 3.00 plans/s");

  const BatchCounts nothing_yet{.total = 10, .elapsed_seconds = 2.0};
  EXPECT_EQ(PlansPerSecond(nothing_yet), 0.0);
  EXPECT_LT(EtaSeconds(nothing_yet), 0.0);
  EXPECT_THAT(ProgressLine(nothing_yet), HasSubstr("ETA --"));
}

TEST(BatchProgress, TheBarFitsTheWidthAndFillsWithTheFractionDone) {
  const BatchCounts half{.total = 10, .planned = 5, .elapsed_seconds = 5.0};
  const std::string bar = ProgressBar(half, 80);
  EXPECT_LE(bar.size(), 80u);
  const size_t open = bar.find('['), close = bar.find(']');
  ASSERT_NE(close, std::string::npos);
  const std::string inside = bar.substr(open + 1, close - open - 1);
  EXPECT_EQ(std::count(inside.begin(), inside.end(), '#'), static_cast<long>(inside.size() / 2));
  EXPECT_THAT(bar, HasSubstr("5/10  0 failed  1.00 plans/s  ETA 5s"));
  EXPECT_LE(ProgressBar(half, 30).size(), 30u);  // too narrow for a bar: the numbers, cut
}

TEST(ProgressReporter, OffATerminalPrintsALineEveryIntervalAndNotesOnTheirOwnLines) {
  std::ostringstream out;
  ProgressReporter reporter(out, /*terminal=*/false, /*every_seconds=*/5.0, 80);
  reporter.Update({.total = 4, .planned = 1, .elapsed_seconds = 1.0});
  EXPECT_EQ(out.str(), "");  // a short batch prints only its summary
  reporter.Update({.total = 4, .planned = 2, .elapsed_seconds = 5.5});
  reporter.Update({.total = 4, .planned = 2, .elapsed_seconds = 7.0});
  reporter.Note("graspctl batch: m.obj: INVALID_ARGUMENT: broken");
  reporter.Update({.total = 4, .planned = 3, .elapsed_seconds = 10.6});
  EXPECT_EQ(out.str(),
            "batch: 2/4 finished (0 failed), 0.36 plans/s, elapsed 6s, ETA 6s\n"
            "graspctl batch: m.obj: INVALID_ARGUMENT: broken\n"
            "batch: 3/4 finished (0 failed), 0.28 plans/s, elapsed 11s, ETA 4s\n");
}

TEST(ProgressReporter, OnATerminalRedrawsOneLineInPlace) {
  std::ostringstream out;
  ProgressReporter reporter(out, /*terminal=*/true, 5.0, 80);
  reporter.Update({.total = 4, .planned = 1, .elapsed_seconds = 1.0});
  reporter.Update({.total = 4, .planned = 2, .elapsed_seconds = 2.0});
  reporter.Finish();
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 0);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), 3);
  EXPECT_THAT(text, HasSubstr("2/4"));
}

}  // namespace
}  // namespace graspd::cli
