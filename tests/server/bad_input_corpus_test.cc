// The hostile-input corpus (tests/data/bad_inputs/cases.json) against the real graspd binary:
// every case gets the status code and the message the manifest names, after every case the
// server still uploads and plans a good mesh, no call stays in flight, and running the whole
// corpus again and again does not grow the server's memory.
//
// The server runs with small limits (kServerFlags) so that the files that must hit them stay
// small: 1 MiB uploads, 64 KiB inline meshes, 1000 faces.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "google/protobuf/util/json_util.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/graspd_process.h"
#include "tests/server/stub_upload.h"
#include "tests/server/wait_util.h"
#include "tests/test_support.h"

namespace graspd::server {
namespace {

constexpr int64_t kMaxUploadBytes = 1 << 20;
const std::vector<std::string> kServerFlags = {
    "--workers",          "2",     "--max_upload_bytes", std::to_string(kMaxUploadBytes),
    "--max_inline_bytes", "65536", "--max_faces",        "1000"};
constexpr double kDefaultDeadlineSeconds = 60;

std::string CorpusPath(const std::string& name) {
  return graspd::testing::TestDataPath("bad_inputs/" + name);
}
std::string CorpusFile(const std::string& name) {
  return graspd::testing::ReadFileOrDie(CorpusPath(name));
}

// One entry of cases.json (the file's "comment" documents the fields).
struct Case {
  std::string name;
  std::string rpc;
  std::string file;
  std::string file_name;
  int repeat = 1;
  std::optional<int64_t> total_bytes;  // nullopt: the real size
  bool declare_total_bytes = true;
  std::string stream = "normal";
  std::string mesh_file;
  std::string inline_file;
  std::string request_json = "{}";
  double deadline_seconds = kDefaultDeadlineSeconds;
  grpc::StatusCode code = grpc::StatusCode::OK;
  std::string message;
  std::optional<int64_t> faces;  // an accepted upload's face count
  // The server must have no call in flight and an idle pool this soon after the answer.
  std::optional<double> idle_within_seconds;
};

grpc::StatusCode CodeFromName(const std::string& name) {
  static const std::vector<std::pair<std::string, grpc::StatusCode>> kCodes = {
      {"OK", grpc::StatusCode::OK},
      {"CANCELLED", grpc::StatusCode::CANCELLED},
      {"INVALID_ARGUMENT", grpc::StatusCode::INVALID_ARGUMENT},
      {"DEADLINE_EXCEEDED", grpc::StatusCode::DEADLINE_EXCEEDED},
      {"NOT_FOUND", grpc::StatusCode::NOT_FOUND},
      {"RESOURCE_EXHAUSTED", grpc::StatusCode::RESOURCE_EXHAUSTED},
      {"FAILED_PRECONDITION", grpc::StatusCode::FAILED_PRECONDITION},
      {"UNAVAILABLE", grpc::StatusCode::UNAVAILABLE},
  };
  for (const auto& [known, code] : kCodes) {
    if (known == name) return code;
  }
  ADD_FAILURE() << "cases.json names an unknown status code " << name;
  return grpc::StatusCode::UNKNOWN;
}

std::vector<Case> LoadCases() {
  const nlohmann::json manifest = nlohmann::json::parse(CorpusFile("cases.json"));
  std::vector<Case> cases;
  for (const nlohmann::json& entry : manifest.at("cases")) {
    Case c;
    c.name = entry.at("name").get<std::string>();
    c.rpc = entry.at("rpc").get<std::string>();
    c.file = entry.value("file", "");
    c.file_name = entry.value("file_name", c.file);
    c.repeat = entry.value("repeat", 1);
    if (entry.contains("total_bytes")) {
      if (entry.at("total_bytes").is_null()) {
        c.declare_total_bytes = false;
      } else {
        c.total_bytes = entry.at("total_bytes").get<int64_t>();
      }
    }
    c.stream = entry.value("stream", "normal");
    c.mesh_file = entry.value("mesh_file", "");
    c.inline_file = entry.value("inline_file", "");
    if (entry.contains("request")) c.request_json = entry.at("request").dump();
    c.deadline_seconds = entry.value("deadline_seconds", kDefaultDeadlineSeconds);
    c.code = CodeFromName(entry.at("code").get<std::string>());
    c.message = entry.value("message", "");
    if (entry.contains("faces")) c.faces = entry.at("faces").get<int64_t>();
    if (entry.contains("idle_within_seconds")) {
      c.idle_within_seconds = entry.at("idle_within_seconds").get<double>();
    }
    cases.push_back(std::move(c));
  }
  return cases;
}

std::string Repeated(const std::string& bytes, int times) {
  std::string out;
  out.reserve(bytes.size() * static_cast<size_t>(times));
  for (int i = 0; i < times; ++i) out += bytes;
  return out;
}

void SetDeadline(grpc::ClientContext* context, double seconds) {
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::duration_cast<std::chrono::system_clock::duration>(
                            std::chrono::duration<double>(seconds)));
}

// UploadMesh as the case says: a normal stream (64 KiB chunks) or one of the broken ones.
grpc::Status UploadCase(v1::GraspPlanner::Stub& stub, const Case& c,
                        v1::UploadMeshResponse* response) {
  const std::string bytes = Repeated(CorpusFile(c.file), c.repeat);
  grpc::ClientContext context;
  SetDeadline(&context, c.deadline_seconds);
  std::unique_ptr<grpc::ClientWriter<v1::UploadMeshRequest>> writer =
      stub.UploadMesh(&context, response);
  v1::UploadMeshRequest metadata;
  metadata.mutable_metadata()->set_file_name(c.file_name);
  if (c.declare_total_bytes) {
    metadata.mutable_metadata()->set_total_bytes(
        c.total_bytes.value_or(static_cast<int64_t>(bytes.size())));
  }
  v1::UploadMeshRequest chunk;
  chunk.set_chunk(bytes.substr(0, bytes.size() / 2));
  if (c.stream == "empty") {
    // nothing at all
  } else if (c.stream == "no_metadata") {
    writer->Write(chunk);
  } else if (c.stream == "metadata_twice") {
    writer->Write(metadata) && writer->Write(metadata);
  } else if (c.stream == "cancel_mid_upload" || c.stream == "stall_mid_upload") {
    // Half the bytes, then the client goes away (cancel) or goes silent without WritesDone
    // until its deadline passes: either way the server must end the call and drop the bytes.
    writer->Write(metadata) && writer->Write(chunk);
    if (c.stream == "cancel_mid_upload") {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      context.TryCancel();
    }
    return writer->Finish();
  } else {
    EXPECT_EQ(c.stream, "normal") << c.name;
    constexpr size_t kChunkBytes = 64 << 10;
    bool ok = writer->Write(metadata);
    for (size_t offset = 0; ok && offset < bytes.size(); offset += kChunkBytes) {
      chunk.set_chunk(bytes.substr(offset, kChunkBytes));
      ok = writer->Write(chunk);
    }
  }
  writer->WritesDone();
  return writer->Finish();
}

std::string UploadOrDie(v1::GraspPlanner::Stub& stub, const std::string& file) {
  v1::UploadMeshResponse response;
  const grpc::Status status =
      graspd::server::testing::UploadThroughStub(stub, CorpusFile(file), file, &response);
  EXPECT_TRUE(status.ok()) << file << ": " << status.error_message();
  return response.mesh_id();
}

template <typename Message>
Message RequestOf(const Case& c, const std::string& good_id, const std::string& mesh_id) {
  std::string json = absl::StrReplaceAll(c.request_json, {{"$GOOD", good_id}, {"$MESH", mesh_id}});
  Message message;
  const auto parsed = google::protobuf::util::JsonStringToMessage(json, &message);
  EXPECT_TRUE(parsed.ok()) << c.name << ": bad request JSON " << json << ": " << parsed.ToString();
  return message;
}

struct PlanOutcome {
  grpc::Status status;
  int updates = 0;
  std::optional<v1::PlanResult> result;
};

PlanOutcome RunPlan(v1::GraspPlanner::Stub& stub, const v1::PlanRequest& request,
                    double deadline_seconds = kDefaultDeadlineSeconds) {
  grpc::ClientContext context;
  SetDeadline(&context, deadline_seconds);
  std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> reader = stub.Plan(&context, request);
  PlanOutcome outcome;
  v1::PlanResponse message;
  while (reader->Read(&message)) {
    if (message.has_result()) {
      outcome.result = message.result();
    } else {
      ++outcome.updates;
    }
  }
  outcome.status = reader->Finish();
  return outcome;
}

// Sends the case; its status, and (for OK plans) a check of the result in `*problem`.
grpc::Status RunCase(v1::GraspPlanner::Stub& stub, const Case& c, const std::string& good_id,
                     std::string* problem) {
  const std::string mesh_id = c.mesh_file.empty() ? "" : UploadOrDie(stub, c.mesh_file);
  if (c.rpc == "UploadMesh") {
    v1::UploadMeshResponse response;
    const grpc::Status status = UploadCase(stub, c, &response);
    if (status.ok() && response.stats().faces() <= 0) *problem = "an accepted upload has no faces";
    if (status.ok() && c.faces.has_value() && response.stats().faces() != *c.faces) {
      *problem = absl::StrCat("the upload was accepted with ", response.stats().faces(),
                              " faces, not ", *c.faces);
    }
    return status;
  }
  if (c.rpc == "Plan") {
    v1::PlanRequest request = RequestOf<v1::PlanRequest>(c, good_id, mesh_id);
    if (!c.inline_file.empty()) {
      request.mutable_inline_mesh()->set_data(Repeated(CorpusFile(c.inline_file), c.repeat));
    }
    const PlanOutcome outcome = RunPlan(stub, request, c.deadline_seconds);
    if (outcome.status.ok()) {
      if (!outcome.result.has_value()) {
        *problem = "an OK plan without a PlanResult";
      } else if (outcome.result->best().faces_size() != 3 || outcome.updates == 0) {
        *problem = absl::StrCat("an OK plan with ", outcome.result->best().faces_size(),
                                " faces and ", outcome.updates, " level updates");
      }
    }
    return outcome.status;
  }
  if (c.rpc == "EvaluateGrasp") {
    grpc::ClientContext context;
    SetDeadline(&context, c.deadline_seconds);
    v1::EvaluateGraspResponse response;
    return stub.EvaluateGrasp(&context, RequestOf<v1::EvaluateGraspRequest>(c, good_id, mesh_id),
                              &response);
  }
  if (c.rpc == "GetMesh") {
    grpc::ClientContext context;
    SetDeadline(&context, c.deadline_seconds);
    v1::GetMeshResponse response;
    return stub.GetMesh(&context, RequestOf<v1::GetMeshRequest>(c, good_id, mesh_id), &response);
  }
  *problem = "cases.json names an unknown rpc " + c.rpc;
  return grpc::Status::OK;
}

// The next client after a hostile one: uploads the good mesh and plans on it.
::testing::AssertionResult StillServes(v1::GraspPlanner::Stub& stub) {
  v1::UploadMeshResponse uploaded;
  const grpc::Status upload = graspd::server::testing::UploadThroughStub(
      stub, CorpusFile("good_octahedron.obj"), "good_octahedron.obj", &uploaded);
  if (!upload.ok()) return ::testing::AssertionFailure() << "upload: " << upload.error_message();
  v1::PlanRequest request;
  request.set_mesh_id(uploaded.mesh_id());
  const PlanOutcome plan = RunPlan(stub, request);
  if (!plan.status.ok()) {
    return ::testing::AssertionFailure() << "plan: " << plan.status.error_message();
  }
  if (!plan.result.has_value() || plan.result->best().faces_size() != 3) {
    return ::testing::AssertionFailure() << "plan returned no 3-contact grasp";
  }
  return ::testing::AssertionSuccess();
}

std::optional<v1::GetServerStatsResponse> Stats(v1::GraspPlanner::Stub& stub) {
  grpc::ClientContext context;
  SetDeadline(&context, 10);
  v1::GetServerStatsResponse response;
  if (!stub.GetServerStats(&context, {}, &response).ok()) return std::nullopt;
  return response;
}

// No call in flight and an idle worker pool: nothing the hostile clients started is left.
bool Idle(v1::GraspPlanner::Stub& stub,
          std::chrono::milliseconds timeout = graspd::server::testing::kWaitTimeout) {
  return graspd::server::testing::WaitUntil(
      [&] {
        const std::optional<v1::GetServerStatsResponse> stats = Stats(stub);
        return stats.has_value() && stats->in_flight_calls() == 0 &&
               stats->worker_pool().active() == 0 && stats->worker_pool().queue_depth() == 0;
      },
      timeout);
}

class BadInputCorpusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(process_.Start(kServerFlags, /*capture_log=*/true));
    stub_ = v1::GraspPlanner::NewStub(
        grpc::CreateChannel(process_.address(), grpc::InsecureChannelCredentials()));
    cases_ = LoadCases();
    good_id_ = UploadOrDie(*stub_, "good_octahedron.obj");
  }

  // One pass over the corpus; with `check`, each case's answer is asserted.
  void RunCorpus(bool check) {
    for (const Case& c : cases_) {
      SCOPED_TRACE(c.name);
      std::string problem;
      const grpc::Status status = RunCase(*stub_, c, good_id_, &problem);
      if (check) {
        EXPECT_EQ(status.error_code(), c.code) << c.name << ": got code " << status.error_code()
                                               << " \"" << status.error_message() << "\"";
        EXPECT_TRUE(absl::StrContains(status.error_message(), c.message))
            << c.name << ": message \"" << status.error_message() << "\" lacks \"" << c.message
            << "\"";
        if (status.error_code() != grpc::StatusCode::OK &&
            status.error_code() != grpc::StatusCode::CANCELLED &&
            status.error_code() != grpc::StatusCode::DEADLINE_EXCEEDED) {
          // An error a client can act on says what is wrong in more than a word.
          EXPECT_GE(status.error_message().size(), 20u) << c.name << ": " << status.error_message();
        }
        EXPECT_TRUE(problem.empty()) << c.name << ": " << problem;
        if (c.idle_within_seconds.has_value()) {
          EXPECT_TRUE(Idle(*stub_, std::chrono::milliseconds(
                                       static_cast<int64_t>(1e3 * *c.idle_within_seconds))))
              << c.name << ": the server still works on it " << *c.idle_within_seconds
              << " s after answering";
        }
        EXPECT_TRUE(StillServes(*stub_)) << "after " << c.name;
      }
    }
  }

  graspd::testing::GraspdProcess process_;
  std::unique_ptr<v1::GraspPlanner::Stub> stub_;
  std::vector<Case> cases_;
  std::string good_id_;
};

TEST_F(BadInputCorpusTest, TheManifestHasEveryKindOfCase) {
  EXPECT_GE(cases_.size(), 30u);
  for (const std::string rpc : {"UploadMesh", "Plan", "EvaluateGrasp", "GetMesh"}) {
    EXPECT_TRUE(std::any_of(cases_.begin(), cases_.end(), [&](const Case& c) {
      return c.rpc == rpc;
    })) << rpc;
  }
  for (const std::string extension : {".obj", ".ply", ".stl", ".off", ".gltf", ".glb"}) {
    EXPECT_TRUE(std::any_of(cases_.begin(), cases_.end(), [&](const Case& c) {
      return absl::EndsWith(c.file, extension);
    })) << extension;
  }
}

TEST_F(BadInputCorpusTest, EveryCaseGetsItsStatusAndMessageAndTheServerKeepsServing) {
  RunCorpus(/*check=*/true);
  EXPECT_TRUE(Idle(*stub_)) << "calls or work left over after the corpus";
  EXPECT_TRUE(process_.running());
}

// Memory returns to its baseline. One warm-up pass fills the caches with the few meshes the
// corpus accepts (and their hierarchies) and lets gRPC, assimp and the allocator reach their
// steady state; the RSS then is the baseline. Three more passes follow, each also repeating
// kHeavyRepeats times the cases that make the server hold most bytes of a call that fails (the
// upload cut at the 1 MiB limit, the inline mesh over its limit, the cancelled upload with its
// half-sent ~450 KB): a leak of what those calls buffer would grow the RSS by at least
// 3 x 20 x ~2 MiB = 120 MiB. The bound, 48 MiB, is well below that and well above what glibc's
// per-thread arenas and gRPC's buffer pools may keep after such a burst (a few MiB here).
TEST_F(BadInputCorpusTest, MemoryReturnsToBaselineOverRepeatedPasses) {
  constexpr int kPasses = 3;
  constexpr int kHeavyRepeats = 20;
  constexpr int64_t kSlackBytes = int64_t{48} << 20;
  std::vector<Case> heavy;
  for (const Case& c : cases_) {
    // (The stalled upload holds as much, but only until its 0.5 s deadline: once per pass.)
    if (c.repeat > 1 && c.stream != "stall_mid_upload") heavy.push_back(c);
  }
  ASSERT_GE(heavy.size(), 3u);
  auto heavy_pass = [&] {
    for (int i = 0; i < kHeavyRepeats; ++i) {
      for (const Case& c : heavy) {
        std::string problem;
        RunCase(*stub_, c, good_id_, &problem);
      }
    }
  };
  RunCorpus(/*check=*/false);
  heavy_pass();
  ASSERT_TRUE(Idle(*stub_));
  const std::optional<v1::GetServerStatsResponse> baseline = Stats(*stub_);
  ASSERT_TRUE(baseline.has_value());
  ASSERT_GT(baseline->rss_bytes(), 0);
  for (int pass = 0; pass < kPasses; ++pass) {
    RunCorpus(/*check=*/false);
    heavy_pass();
  }
  ASSERT_TRUE(Idle(*stub_));
  const std::optional<v1::GetServerStatsResponse> after = Stats(*stub_);
  ASSERT_TRUE(after.has_value());
  const int64_t growth = after->rss_bytes() - baseline->rss_bytes();
  std::cout << "graspd RSS " << baseline->rss_bytes() / 1024 << " KiB -> "
            << after->rss_bytes() / 1024 << " KiB after " << kPasses << " passes\n";
  if (graspd::testing::kRssShowsLeaks) {
    EXPECT_LT(growth, kSlackBytes)
        << "RSS " << baseline->rss_bytes() << " -> " << after->rss_bytes() << " bytes over "
        << kPasses << " passes of " << cases_.size() << " cases";
  }
  EXPECT_TRUE(StillServes(*stub_));
}

}  // namespace
}  // namespace graspd::server
