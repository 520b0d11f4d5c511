// graspd-load: drives a graspd server with a request mix for a bounded time and reports
// throughput, latency percentiles per RPC, status codes, the server's queue/build/solve times
// and the server's RSS over time (GetServerStats, polled every second). See bench/README.md.
//
//   graspd-load --server 127.0.0.1:50051 --mesh tests/data/meshes/stanford-bunny.obj
//       --streams 8 --duration_s 30 --mix plan=8,evaluate=1,upload=1 --json out.json --plot out.png
//   graspd-load ... --rate 20          # open loop: 20 requests/s (latency from the intended start)
//
// --server A,B,C spreads the calls over several replicas (gRPC round_robin); the server
// statistics then come from the first one.
// Traffic goes only to 127.0.0.1 / localhost / ::1 or a host given with --test_host, unless
// --allow_remote. Every run is bounded (--duration_s <= 3600, --max_requests <= 2,000,000).
// Deterministic: request i's RPC, mesh and seed come from --seed and i alone. SIGINT stops the
// run early (in-flight calls are cancelled) and still writes the report.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "client/graspd_client/mesh_source.h"
#include "google/protobuf/util/json_util.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "nlohmann/json.hpp"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;
using graspd::client::MeshSource;
namespace v1 = graspd::v1;

constexpr double kMaxDurationSeconds = 3600;
constexpr int64_t kMaxRequests = 2'000'000;
constexpr int kMaxStreams = 1024;
constexpr double kMaxRate = 100'000;
constexpr size_t kMaxLatencySamples = 20'000;  // per RPC, kept in the JSON for plots

enum class Op { kPlan = 0, kEvaluate = 1, kUpload = 2 };
constexpr const char* kOpNames[] = {"plan", "evaluate", "upload"};

struct Config {
  std::string server;
  std::vector<std::string> test_hosts;
  bool allow_remote = false;
  int streams = 4;         // closed loop (rate == 0)
  double rate = 0.0;       // open loop, requests/s
  int max_in_flight = 64;  // open loop: senders
  double duration_s = 10.0;
  int64_t max_requests = 1'000'000;
  std::vector<std::string> meshes;
  std::vector<std::pair<Op, int>> mix = {{Op::kPlan, 1}};
  uint64_t seed = 1;
  int restarts = 1;
  double reach_bound = 0.3;
  bool distinct_uploads = false;  // uploads send never-seen mesh bytes (a new id each)
  bool uncached = false;          // every plan first uploads never-seen bytes, then plans on them
  double timeout_s = 60.0;
  std::string json_out;
  std::string plot_out;
  std::string plot_script = GRASPD_PLOT_SCRIPT;
  std::string python = "/usr/bin/python3";  // Debian's, which has python3-matplotlib
  int channels = 4;
  // Closed loop: a stream whose call got RESOURCE_EXHAUSTED waits this long before its next
  // call (as the server's message asks), so a full queue is not hammered in a tight loop.
  double backoff_ms = 100.0;
};

struct Record {
  Op op = Op::kPlan;
  int code = 0;
  double start_s = 0.0;     // intended start, since the run began
  double latency_ms = 0.0;  // from the intended start to completion
  double queue_ms = -1.0;   // plans: the server's PlanResult times
  double build_ms = -1.0;
  double solve_ms = -1.0;
  bool from_cache = false;
};

struct ServerSample {
  double t = 0.0;
  int64_t rss_bytes = 0;
  int64_t queue_depth = 0;
  int64_t in_flight = 0;
  int64_t rejected = 0;
  int active = 0;
};

std::atomic<bool> g_stop{false};

const char* CodeName(int code) {
  static constexpr const char* kNames[] = {"OK",
                                           "CANCELLED",
                                           "UNKNOWN",
                                           "INVALID_ARGUMENT",
                                           "DEADLINE_EXCEEDED",
                                           "NOT_FOUND",
                                           "ALREADY_EXISTS",
                                           "PERMISSION_DENIED",
                                           "RESOURCE_EXHAUSTED",
                                           "FAILED_PRECONDITION",
                                           "ABORTED",
                                           "OUT_OF_RANGE",
                                           "UNIMPLEMENTED",
                                           "INTERNAL",
                                           "UNAVAILABLE",
                                           "DATA_LOSS",
                                           "UNAUTHENTICATED"};
  return code >= 0 && code <= 16 ? kNames[code] : "UNKNOWN";
}

[[noreturn]] void Usage(const std::string& error) {
  std::cerr
      << "graspd-load: " << error << "\n"
      << "usage: graspd-load --mesh FILE [--mesh FILE...] [--server HOST:PORT[,HOST:PORT...]]\n"
         "  [--streams N | --rate R [--max_in_flight N]] [--duration_s S] "
         "[--max_requests N]\n"
         "  [--mix plan=8,evaluate=1,upload=1] [--seed S] [--restarts N] "
         "[--reach_bound R]\n"
         "  [--distinct_uploads] [--uncached] [--timeout_s S] [--backoff_ms MS] [--json OUT] "
         "[--plot OUT.png] "
         "[--python PATH]\n"
         "  [--test_host HOST]... [--allow_remote] [--channels N]\n";
  std::exit(2);
}

template <typename T>
T ParseNumber(const std::string& flag, const std::string& value, T min, T max) {
  T out{};
  bool ok = false;
  if constexpr (std::is_floating_point_v<T>) {
    ok = absl::SimpleAtod(value, &out);
  } else {
    ok = absl::SimpleAtoi(value, &out);
  }
  if (!ok || !(out >= min && out <= max)) {
    Usage(absl::StrCat("--", flag, " = ", value, ": must be a number from ", min, " to ", max));
  }
  return out;
}

Config ParseFlags(int argc, char** argv) {
  Config c;
  const char* env = std::getenv("GRASPD_SERVER");
  c.server = env != nullptr && *env != '\0' ? env : "127.0.0.1:50051";
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) Usage(absl::StrCat("unexpected argument ", arg));
    arg = arg.substr(2);
    std::string value;
    bool has_value = false;
    if (size_t eq = arg.find('='); eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_value = true;
    }
    auto take = [&]() -> std::string {
      if (has_value) return value;
      if (i + 1 >= argc) Usage(absl::StrCat("--", arg, " needs a value"));
      return argv[++i];
    };
    if (arg == "allow_remote") {
      c.allow_remote = true;
    } else if (arg == "distinct_uploads") {
      c.distinct_uploads = true;
    } else if (arg == "uncached") {
      c.uncached = true;
    } else if (arg == "server") {
      c.server = take();
    } else if (arg == "test_host") {
      c.test_hosts.push_back(take());
    } else if (arg == "streams") {
      c.streams = ParseNumber<int>(arg, take(), 1, kMaxStreams);
    } else if (arg == "rate") {
      c.rate = ParseNumber<double>(arg, take(), 0.001, kMaxRate);
    } else if (arg == "max_in_flight") {
      c.max_in_flight = ParseNumber<int>(arg, take(), 1, kMaxStreams);
    } else if (arg == "duration_s") {
      c.duration_s = ParseNumber<double>(arg, take(), 0.1, kMaxDurationSeconds);
    } else if (arg == "max_requests") {
      c.max_requests = ParseNumber<int64_t>(arg, take(), 1, kMaxRequests);
    } else if (arg == "mesh") {
      c.meshes.push_back(take());
    } else if (arg == "seed") {
      c.seed = ParseNumber<uint64_t>(arg, take(), 0, UINT64_MAX);
    } else if (arg == "restarts") {
      c.restarts = ParseNumber<int>(arg, take(), 1, 10'000);
    } else if (arg == "reach_bound") {
      c.reach_bound = ParseNumber<double>(arg, take(), 1e-6, 100);
    } else if (arg == "timeout_s") {
      c.timeout_s = ParseNumber<double>(arg, take(), 0.1, 3600);
    } else if (arg == "backoff_ms") {
      c.backoff_ms = ParseNumber<double>(arg, take(), 0, 60'000);
    } else if (arg == "channels") {
      c.channels = ParseNumber<int>(arg, take(), 1, 64);
    } else if (arg == "json") {
      c.json_out = take();
    } else if (arg == "plot") {
      c.plot_out = take();
    } else if (arg == "plot_script") {
      c.plot_script = take();
    } else if (arg == "python") {
      c.python = take();
    } else if (arg == "mix") {
      c.mix.clear();
      for (absl::string_view part : absl::StrSplit(take(), ',', absl::SkipEmpty())) {
        std::vector<std::string> kv = absl::StrSplit(part, '=');
        if (kv.size() != 2) Usage(absl::StrCat("--mix: bad entry ", part));
        const int weight = ParseNumber<int>("mix", kv[1], 0, 1'000'000);
        Op op;
        if (kv[0] == "plan") {
          op = Op::kPlan;
        } else if (kv[0] == "evaluate") {
          op = Op::kEvaluate;
        } else if (kv[0] == "upload") {
          op = Op::kUpload;
        } else {
          Usage(absl::StrCat("--mix: unknown RPC ", kv[0], " (plan, evaluate, upload)"));
        }
        if (weight > 0) c.mix.emplace_back(op, weight);
      }
      if (c.mix.empty()) Usage("--mix has no RPC with a positive weight");
    } else if (arg == "help") {
      Usage("help");
    } else {
      Usage(absl::StrCat("unknown flag --", arg));
    }
  }
  if (c.meshes.empty()) Usage("give at least one --mesh");
  if (c.uncached || c.distinct_uploads) {  // they append a '#' comment line to the bytes
    for (const std::string& mesh : c.meshes) {
      if (!absl::EndsWithIgnoreCase(mesh, ".obj") && !absl::EndsWithIgnoreCase(mesh, ".off")) {
        Usage(absl::StrCat("--uncached / --distinct_uploads need OBJ or OFF meshes: ", mesh));
      }
    }
  }
  return c;
}

// The host part of "host:port", "[v6]:port" or "dns:///host:port".
std::string HostOf(std::string address) {
  if (size_t scheme = address.find(":///"); scheme != std::string::npos) {
    address = address.substr(scheme + 4);
  } else if (address.rfind("ipv4:", 0) == 0 || address.rfind("ipv6:", 0) == 0) {
    address = address.substr(5);
  }
  if (!address.empty() && address[0] == '[') {
    const size_t end = address.find(']');
    return end == std::string::npos ? address : address.substr(1, end - 1);
  }
  const size_t colon = address.rfind(':');
  return colon == std::string::npos ? address : address.substr(0, colon);
}

// --server A,B,C: several replicas, balanced per call by gRPC's round_robin.
std::vector<std::string> Servers(const Config& c) { return absl::StrSplit(c.server, ','); }

// The gRPC target for the replicas: one address as given, several as an ipv4: list.
std::string Target(const Config& c) {
  const std::vector<std::string> servers = Servers(c);
  return servers.size() == 1 ? servers[0] : "ipv4:" + c.server;
}

bool IsLocalOrTestHost(const Config& c) {
  for (const std::string& server : Servers(c)) {
    const std::string host = HostOf(server);
    if (host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0) continue;
    if (std::find(c.test_hosts.begin(), c.test_hosts.end(), host) == c.test_hosts.end()) {
      return false;
    }
  }
  return true;
}

double Percentile(std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const size_t rank = static_cast<size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[std::clamp<size_t>(rank, 1, sorted.size()) - 1];
}

nlohmann::json Summary(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values) sum += v;
  return {{"count", values.size()},
          {"mean", values.empty() ? 0.0 : sum / static_cast<double>(values.size())},
          {"p50", Percentile(values, 0.50)},
          {"p90", Percentile(values, 0.90)},
          {"p99", Percentile(values, 0.99)},
          {"p999", Percentile(values, 0.999)},
          {"max", values.empty() ? 0.0 : values.back()}};
}

nlohmann::json ProtoJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  std::string text;
  (void)google::protobuf::util::MessageToJsonString(message, &text, options);
  return nlohmann::json::parse(text);
}

// One mesh of the mix: its bytes, id and a grasp (faces) to evaluate, found by the warm-up.
struct MeshInfo {
  std::string path;
  MeshSource source;
  std::vector<int32_t> faces;
};

// The in-flight calls' contexts, so SIGINT can cancel them.
class ActiveCalls {
 public:
  void Add(grpc::ClientContext* c) {
    std::lock_guard<std::mutex> lock(mu_);
    calls_.insert(c);
    if (cancelled_) c->TryCancel();
  }
  void Remove(grpc::ClientContext* c) {
    std::lock_guard<std::mutex> lock(mu_);
    calls_.erase(c);
  }
  void CancelAll() {
    std::lock_guard<std::mutex> lock(mu_);
    cancelled_ = true;
    for (grpc::ClientContext* c : calls_) c->TryCancel();
  }

 private:
  std::mutex mu_;
  std::set<grpc::ClientContext*> calls_;
  bool cancelled_ = false;
};

class Driver {
 public:
  Driver(const Config& config, std::vector<std::shared_ptr<grpc::Channel>> channels,
         std::vector<MeshInfo> meshes)
      : c_(config), meshes_(std::move(meshes)) {
    for (auto& ch : channels) stubs_.push_back(v1::GraspPlanner::NewStub(ch));
    for (const auto& [op, weight] : c_.mix) total_weight_ += weight;
  }

  ActiveCalls& active() { return active_; }

  // Runs the load; returns every record and the wall time the run took.
  std::vector<Record> Run(double* elapsed_s) {
    start_ = Clock::now();
    deadline_ = start_ + std::chrono::microseconds(static_cast<int64_t>(c_.duration_s * 1e6));
    const int senders = c_.rate > 0 ? c_.max_in_flight : c_.streams;
    std::vector<std::vector<Record>> per_thread(static_cast<size_t>(senders));
    std::vector<std::thread> threads;
    for (int t = 0; t < senders; ++t) {
      threads.emplace_back([this, t, &per_thread] { Sender(t, &per_thread[t]); });
    }
    for (std::thread& t : threads) t.join();
    *elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
    std::vector<Record> all;
    for (auto& v : per_thread) all.insert(all.end(), v.begin(), v.end());
    std::sort(all.begin(), all.end(),
              [](const Record& a, const Record& b) { return a.start_s < b.start_s; });
    return all;
  }

 private:
  void Sender(int thread, std::vector<Record>* out) {
    v1::GraspPlanner::Stub& stub = *stubs_[static_cast<size_t>(thread) % stubs_.size()];
    while (!g_stop.load()) {
      const int64_t i = next_.fetch_add(1);
      if (i >= c_.max_requests) return;
      Clock::time_point intended = Clock::now();
      if (c_.rate > 0) {
        intended = start_ + std::chrono::nanoseconds(
                                static_cast<int64_t>(static_cast<double>(i) * 1e9 / c_.rate));
        if (intended >= deadline_) return;
        while (Clock::now() < intended && !g_stop.load()) {
          std::this_thread::sleep_until(
              std::min(intended, Clock::now() + std::chrono::milliseconds(100)));
        }
        if (g_stop.load()) return;
      } else if (intended >= deadline_) {
        return;
      }
      out->push_back(Issue(stub, i, intended));
      if (c_.rate <= 0 && c_.backoff_ms > 0 &&
          out->back().code == static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED)) {
        const auto until =
            Clock::now() + std::chrono::microseconds(static_cast<int64_t>(c_.backoff_ms * 1e3));
        while (Clock::now() < until && !g_stop.load()) {
          std::this_thread::sleep_until(
              std::min(until, Clock::now() + std::chrono::milliseconds(100)));
        }
      }
    }
  }

  // Request i's RPC, mesh and seed depend on (seed, i) only.
  Record Issue(v1::GraspPlanner::Stub& stub, int64_t i, Clock::time_point intended) {
    std::mt19937_64 rng(c_.seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(i));
    int pick = static_cast<int>(rng() % static_cast<uint64_t>(total_weight_));
    Op op = c_.mix.front().first;
    for (const auto& [o, weight] : c_.mix) {
      if (pick < weight) {
        op = o;
        break;
      }
      pick -= weight;
    }
    const MeshInfo& mesh = meshes_[rng() % meshes_.size()];
    Record r;
    r.op = op;
    r.start_s = std::chrono::duration<double>(intended - start_).count();
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::microseconds(static_cast<int64_t>(c_.timeout_s * 1e6)));
    context.AddMetadata("x-request-id", absl::StrCat("load-", c_.seed, "-", i));
    active_.Add(&context);
    grpc::Status status;
    switch (op) {
      case Op::kPlan: {
        v1::PlanRequest request;
        request.set_mesh_id(mesh.source.id());
        if (c_.uncached) {  // a context serves one call only: the upload gets its own
          grpc::ClientContext upload_context;
          upload_context.set_deadline(context.deadline());
          active_.Add(&upload_context);
          std::string id;
          status = Upload(stub, &upload_context, mesh, /*distinct=*/true, i, &id);
          active_.Remove(&upload_context);
          if (!status.ok()) break;
          request.set_mesh_id(id);
        }
        request.mutable_parameters()->set_reach_bound(c_.reach_bound);
        request.set_restarts(c_.restarts);
        request.set_seed(rng());
        auto reader = stub.Plan(&context, request);
        v1::PlanResponse response;
        while (reader->Read(&response)) {
          if (response.has_result()) {
            const v1::PlanResult& result = response.result();
            r.queue_ms = 1e3 * result.queue_seconds();
            r.build_ms = 1e3 * result.build_seconds();
            r.solve_ms = 1e3 * result.solve_seconds();
            r.from_cache = result.hierarchy_from_cache();
          }
        }
        status = reader->Finish();
        break;
      }
      case Op::kEvaluate: {
        v1::EvaluateGraspRequest request;
        request.mutable_faces()->set_mesh_id(mesh.source.id());
        for (int32_t f : mesh.faces) request.mutable_faces()->add_faces(f);
        request.mutable_parameters()->set_reach_bound(c_.reach_bound);
        v1::EvaluateGraspResponse response;
        status = stub.EvaluateGrasp(&context, request, &response);
        break;
      }
      case Op::kUpload:
        status = Upload(stub, &context, mesh, c_.distinct_uploads, i, nullptr);
        break;
    }
    active_.Remove(&context);
    r.code = static_cast<int>(status.error_code());
    r.latency_ms = 1e3 * std::chrono::duration<double>(Clock::now() - intended).count();
    return r;
  }

  // Uploads `mesh` (distinct: with a comment line appended, which makes new bytes, so a new
  // id, without changing the mesh; OBJ/OFF only). `*id` (optional) gets the mesh id.
  static grpc::Status Upload(v1::GraspPlanner::Stub& stub, grpc::ClientContext* context,
                             const MeshInfo& mesh, bool distinct, int64_t i, std::string* id) {
    std::string bytes = mesh.source.bytes();
    if (distinct) absl::StrAppend(&bytes, "\n# graspd-load variant ", i, "\n");
    v1::UploadMeshResponse response;
    auto writer = stub.UploadMesh(context, &response);
    v1::UploadMeshRequest message;
    message.mutable_metadata()->set_file_name(mesh.source.file_name());
    message.mutable_metadata()->set_total_bytes(static_cast<int64_t>(bytes.size()));
    bool ok = writer->Write(message);
    constexpr size_t kChunk = size_t{256} << 10;
    for (size_t at = 0; ok && at < bytes.size(); at += kChunk) {
      message.set_chunk(bytes.substr(at, kChunk));
      ok = writer->Write(message);
    }
    writer->WritesDone();
    grpc::Status status = writer->Finish();
    if (id != nullptr) *id = response.mesh_id();
    return status;
  }

  const Config& c_;
  std::vector<MeshInfo> meshes_;
  std::vector<std::unique_ptr<v1::GraspPlanner::Stub>> stubs_;
  int total_weight_ = 0;
  std::atomic<int64_t> next_{0};
  Clock::time_point start_;
  Clock::time_point deadline_;
  ActiveCalls active_;
};

// Polls GetServerStats every second until `done`.
class StatsPoller {
 public:
  StatsPoller(std::shared_ptr<grpc::Channel> channel, Clock::time_point start)
      : stub_(v1::GraspPlanner::NewStub(channel)), start_(start) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~StatsPoller() { Stop(); }
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      done_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  std::vector<ServerSample> samples() {
    std::lock_guard<std::mutex> lock(mu_);
    return samples_;
  }
  bool Poll(v1::GetServerStatsResponse* out) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    return stub_->GetServerStats(&context, {}, out).ok();
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mu_);
    while (!done_) {
      lock.unlock();
      v1::GetServerStatsResponse stats;
      const bool ok = Poll(&stats);
      lock.lock();
      if (ok) {
        samples_.push_back({.t = std::chrono::duration<double>(Clock::now() - start_).count(),
                            .rss_bytes = stats.rss_bytes(),
                            .queue_depth = stats.worker_pool().queue_depth(),
                            .in_flight = stats.in_flight_calls(),
                            .rejected = stats.worker_pool().rejected(),
                            .active = stats.worker_pool().active()});
      }
      cv_.wait_for(lock, std::chrono::seconds(1), [this] { return done_; });
    }
  }

  std::unique_ptr<v1::GraspPlanner::Stub> stub_;
  Clock::time_point start_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool done_ = false;
  std::vector<ServerSample> samples_;
  std::thread thread_;
};

// Uploads every mesh and plans once on each (not recorded) for the faces evaluate uses.
bool WarmUp(const Config& c, const std::shared_ptr<grpc::Channel>& channel,
            std::vector<MeshInfo>* meshes) {
  auto stub = v1::GraspPlanner::NewStub(channel);
  for (MeshInfo& mesh : *meshes) {
    {
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
      v1::UploadMeshResponse response;
      auto writer = stub->UploadMesh(&context, &response);
      v1::UploadMeshRequest message;
      message.mutable_metadata()->set_file_name(mesh.source.file_name());
      writer->Write(message);
      message.set_chunk(mesh.source.bytes());
      writer->Write(message);
      writer->WritesDone();
      const grpc::Status status = writer->Finish();
      if (!status.ok()) {
        std::cerr << "graspd-load: uploading " << mesh.path << " failed: " << status.error_message()
                  << "\n";
        return false;
      }
    }
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(300));
    v1::PlanRequest request;
    request.set_mesh_id(mesh.source.id());
    request.mutable_parameters()->set_reach_bound(c.reach_bound);
    request.set_seed(c.seed);
    auto reader = stub->Plan(&context, request);
    v1::PlanResponse response;
    while (reader->Read(&response)) {
      if (response.has_result()) {
        mesh.faces.assign(response.result().best().faces().begin(),
                          response.result().best().faces().end());
      }
    }
    const grpc::Status status = reader->Finish();
    if (!status.ok() || mesh.faces.empty()) {
      std::cerr << "graspd-load: warm-up plan on " << mesh.path
                << " failed: " << status.error_message() << "\n";
      return false;
    }
  }
  return true;
}

nlohmann::json Report(const Config& c, const std::vector<Record>& records, double elapsed_s,
                      const std::vector<ServerSample>& samples,
                      const v1::GetServerStatsResponse* final_stats, bool interrupted) {
  nlohmann::json j;
  j["config"] = {{"server", c.server},
                 {"mode", c.rate > 0 ? "open" : "closed"},
                 {"streams", c.streams},
                 {"rate", c.rate},
                 {"max_in_flight", c.max_in_flight},
                 {"duration_s", c.duration_s},
                 {"max_requests", c.max_requests},
                 {"meshes", c.meshes},
                 {"seed", c.seed},
                 {"restarts", c.restarts},
                 {"reach_bound", c.reach_bound},
                 {"distinct_uploads", c.distinct_uploads},
                 {"uncached", c.uncached},
                 {"timeout_s", c.timeout_s},
                 {"backoff_ms", c.backoff_ms}};
  nlohmann::json mix = nlohmann::json::object();
  for (const auto& [op, weight] : c.mix) mix[kOpNames[static_cast<int>(op)]] = weight;
  j["config"]["mix"] = mix;
  j["elapsed_s"] = elapsed_s;
  j["interrupted"] = interrupted;
  j["requests"] = records.size();
  std::map<std::string, int64_t> codes;
  int64_t ok = 0;
  for (const Record& r : records) {
    ++codes[CodeName(r.code)];
    ok += r.code == 0;
  }
  j["status_counts"] = codes;
  j["ok"] = ok;
  j["throughput_rps"] = elapsed_s > 0 ? static_cast<double>(ok) / elapsed_s : 0.0;
  nlohmann::json rpcs = nlohmann::json::object();
  nlohmann::json samples_ms = nlohmann::json::object();
  for (int o = 0; o < 3; ++o) {
    std::vector<double> latency, ok_latency, queue, build, solve;
    std::map<std::string, int64_t> rpc_codes;
    int64_t from_cache = 0;
    for (const Record& r : records) {
      if (static_cast<int>(r.op) != o) continue;
      latency.push_back(r.latency_ms);
      ++rpc_codes[CodeName(r.code)];
      if (r.code != 0) continue;
      ok_latency.push_back(r.latency_ms);
      if (r.queue_ms >= 0) {
        queue.push_back(r.queue_ms);
        build.push_back(r.build_ms);
        solve.push_back(r.solve_ms);
        from_cache += r.from_cache;
      }
    }
    if (latency.empty()) continue;
    nlohmann::json rpc = {{"count", latency.size()},
                          {"ok", ok_latency.size()},
                          {"status_counts", rpc_codes},
                          {"throughput_rps", elapsed_s > 0 ? ok_latency.size() / elapsed_s : 0.0},
                          {"latency_ms", Summary(latency)},
                          {"ok_latency_ms", Summary(ok_latency)}};
    if (o == static_cast<int>(Op::kPlan)) {
      rpc["server_queue_ms"] = Summary(queue);
      rpc["server_build_ms"] = Summary(build);
      rpc["server_solve_ms"] = Summary(solve);
      rpc["hierarchy_from_cache"] = from_cache;
    }
    rpcs[kOpNames[o]] = rpc;
    // An evenly spaced subsample for the plot (all of them when few).
    std::vector<double> kept;
    const size_t step = std::max<size_t>(1, latency.size() / kMaxLatencySamples);
    for (size_t i = 0; i < latency.size(); i += step) kept.push_back(latency[i]);
    samples_ms[kOpNames[o]] = kept;
  }
  j["rpcs"] = rpcs;
  j["latency_samples_ms"] = samples_ms;
  // Per-second series of completions (by intended start + latency).
  const int bins = std::max(1, static_cast<int>(std::ceil(elapsed_s)));
  std::vector<std::vector<double>> per_bin(static_cast<size_t>(bins));
  std::vector<int64_t> errors(static_cast<size_t>(bins), 0);
  for (const Record& r : records) {
    const int b = std::clamp(static_cast<int>(r.start_s + r.latency_ms / 1e3), 0, bins - 1);
    if (r.code == 0) {
      per_bin[static_cast<size_t>(b)].push_back(r.latency_ms);
    } else {
      ++errors[static_cast<size_t>(b)];
    }
  }
  nlohmann::json series = nlohmann::json::array();
  for (int b = 0; b < bins; ++b) {
    std::vector<double>& v = per_bin[static_cast<size_t>(b)];
    std::sort(v.begin(), v.end());
    // The last bin may be partial: rates are per second of the bin's real width.
    const double width = std::clamp(elapsed_s - b, 1e-3, 1.0);
    series.push_back({{"t", b},
                      {"width_s", width},
                      {"ok_per_s", static_cast<double>(v.size()) / width},
                      {"errors_per_s", static_cast<double>(errors[static_cast<size_t>(b)]) / width},
                      {"ok", v.size()},
                      {"errors", errors[static_cast<size_t>(b)]},
                      {"p50_ms", Percentile(v, 0.5)},
                      {"p99_ms", Percentile(v, 0.99)}});
  }
  j["timeseries"] = series;
  nlohmann::json server = nlohmann::json::array();
  int64_t rss_max = 0;
  for (const ServerSample& s : samples) {
    server.push_back({{"t", s.t},
                      {"rss_bytes", s.rss_bytes},
                      {"queue_depth", s.queue_depth},
                      {"in_flight", s.in_flight},
                      {"active", s.active},
                      {"rejected", s.rejected}});
    rss_max = std::max(rss_max, s.rss_bytes);
  }
  j["server_samples"] = server;
  if (!samples.empty()) {
    j["server_rss_bytes"] = {
        {"start", samples.front().rss_bytes}, {"end", samples.back().rss_bytes}, {"max", rss_max}};
  }
  if (final_stats != nullptr) j["server_stats_final"] = ProtoJson(*final_stats);
  return j;
}

void PrintReport(const nlohmann::json& j) {
  std::cout << "graspd-load: " << j["requests"] << " requests in " << j["elapsed_s"] << " s ("
            << j["config"]["mode"] << " loop), " << j["ok"] << " OK, "
            << j["throughput_rps"].get<double>() << " OK/s\n";
  std::cout << "status codes: " << j["status_counts"].dump() << "\n";
  for (const auto& [name, rpc] : j["rpcs"].items()) {
    const auto& l = rpc["latency_ms"];
    std::cout << absl::StrCat("  ", name, ": ", rpc["count"].get<int64_t>(), " calls, ",
                              rpc["throughput_rps"].get<double>(), " OK/s; latency ms p50 ",
                              l["p50"].get<double>(), " p90 ", l["p90"].get<double>(), " p99 ",
                              l["p99"].get<double>(), " p99.9 ", l["p999"].get<double>(), " max ",
                              l["max"].get<double>(), "\n");
    if (rpc["ok"].get<int64_t>() != rpc["count"].get<int64_t>()) {
      const auto& o = rpc["ok_latency_ms"];
      std::cout << absl::StrCat("    OK calls only: p50 ", o["p50"].get<double>(), " p90 ",
                                o["p90"].get<double>(), " p99 ", o["p99"].get<double>(), " p99.9 ",
                                o["p999"].get<double>(), " max ", o["max"].get<double>(), "\n");
    }
    if (rpc.contains("server_solve_ms")) {
      std::cout << absl::StrCat(
          "    server (OK plans): queue p50 ", rpc["server_queue_ms"]["p50"].get<double>(), " p99 ",
          rpc["server_queue_ms"]["p99"].get<double>(), " | build p50 ",
          rpc["server_build_ms"]["p50"].get<double>(), " p99 ",
          rpc["server_build_ms"]["p99"].get<double>(), " | solve p50 ",
          rpc["server_solve_ms"]["p50"].get<double>(), " p99 ",
          rpc["server_solve_ms"]["p99"].get<double>(), " ms; hierarchy from cache ",
          rpc["hierarchy_from_cache"].get<int64_t>(), "\n");
    }
  }
  if (j.contains("server_rss_bytes")) {
    const auto& r = j["server_rss_bytes"];
    std::cout << absl::StrCat("server RSS MiB: start ", r["start"].get<int64_t>() >> 20, " end ",
                              r["end"].get<int64_t>() >> 20, " max ", r["max"].get<int64_t>() >> 20,
                              "\n");
  }
}

int RunPlot(const Config& c) {
  std::vector<std::string> args = {c.python, c.plot_script, c.json_out, c.plot_out};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, c.python.c_str(), nullptr, nullptr, argv.data(), environ) != 0) return 1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return 1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const Config c = ParseFlags(argc, argv);
  if (!c.allow_remote && !IsLocalOrTestHost(c)) {
    std::cerr << "graspd-load: refusing to load " << c.server
              << ": only 127.0.0.1, localhost, ::1 and --test_host hosts are allowed "
                 "(--allow_remote to override)\n";
    return 2;
  }
  if (!c.plot_out.empty() && c.json_out.empty()) Usage("--plot needs --json (the plot reads it)");
  std::vector<MeshInfo> meshes;
  for (const std::string& path : c.meshes) {
    absl::StatusOr<MeshSource> source = MeshSource::FromFile(path);
    if (!source.ok()) {
      std::cerr << "graspd-load: " << source.status().message() << "\n";
      return 2;
    }
    meshes.push_back({.path = path, .source = *source, .faces = {}});
  }

  // SIGINT / SIGTERM: stop issuing, cancel what is in flight, report. Taken by sigwait.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::vector<std::shared_ptr<grpc::Channel>> channels;
  for (int i = 0; i < c.channels; ++i) {
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);  // one connection per channel
    args.SetInt("graspd_load_channel", i);
    args.SetMaxReceiveMessageSize(64 << 20);
    if (Servers(c).size() > 1) args.SetLoadBalancingPolicyName("round_robin");
    channels.push_back(
        grpc::CreateCustomChannel(Target(c), grpc::InsecureChannelCredentials(), args));
  }
  if (!channels[0]->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(10))) {
    std::cerr << "graspd-load: cannot connect to " << c.server << "\n";
    return 1;
  }
  if (!WarmUp(c, channels[0], &meshes)) return 1;

  Driver driver(c, channels, std::move(meshes));
  std::atomic<bool> finished{false};
  std::thread signal_thread([&] {
    const timespec tick = {0, 100'000'000};
    while (!finished.load()) {
      if (sigtimedwait(&signals, nullptr, &tick) > 0) {
        std::cerr << "graspd-load: interrupted, stopping" << std::endl;
        g_stop.store(true);
        driver.active().CancelAll();
        return;
      }
    }
  });

  // The server's statistics (RSS, queue) come from the first replica only: a balanced channel
  // would mix replicas sample by sample.
  StatsPoller poller(Servers(c).size() == 1
                         ? channels[0]
                         : grpc::CreateChannel(Servers(c)[0], grpc::InsecureChannelCredentials()),
                     Clock::now());
  double elapsed_s = 0.0;
  std::vector<Record> records = driver.Run(&elapsed_s);
  poller.Stop();
  finished.store(true);
  signal_thread.join();
  v1::GetServerStatsResponse final_stats;
  const bool have_final = poller.Poll(&final_stats);

  const nlohmann::json report = Report(c, records, elapsed_s, poller.samples(),
                                       have_final ? &final_stats : nullptr, g_stop.load());
  PrintReport(report);
  if (!c.json_out.empty()) {
    std::ofstream out(c.json_out, std::ios::trunc);
    out << report.dump(1) << "\n";
    if (!out.good()) {
      std::cerr << "graspd-load: cannot write " << c.json_out << "\n";
      return 1;
    }
  }
  if (!c.plot_out.empty() && RunPlot(c) != 0) {
    std::cerr << "graspd-load: plotting failed (python3-matplotlib installed?)\n";
    return 1;
  }
  return 0;
}
