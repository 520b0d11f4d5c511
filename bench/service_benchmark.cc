// What the gRPC service costs and buys, measured against the real graspd binary (the one built
// with it, or $GRASPD_BINARY: another build's, to compare servers side by side) spawned on free
// 127.0.0.1 ports and driven through the generated stub. Prints per-seed / per-round rows and
// medians; it is a harness, not a timed test. Four measurements:
//   latency     Plan through gRPC (graspd --workers 1, hierarchy cached) vs the same
//               RunRestarts in this process, interleaved per seed; faces must be identical.
//   cache       first Plan on a fresh server (hierarchy built) vs the second, identical Plan.
//   throughput  a closed loop of --clients threads against --workers 1, then 2 (order
//               alternating per pair), --pairs times; plans/s and the 2/1 ratio.
//   upload      UploadMesh alone (hash, parse, validate, orient): a fresh server's first upload,
//               then --rounds uploads of other bytes (the mesh plus an OBJ comment) to the same,
//               warm server; --cold_rounds servers. Not run unless asked for (--only upload).
// Usage:
//   service_benchmark [--mesh NAME] [--seeds N] [--rounds N] [--cold_rounds N] [--pairs N]
//                     [--requests N] [--clients N] [--r R]
//                     [--only latency|cache|throughput|upload]
//                     [--chunk_kib K] [--timeout_s S]
// MESH is a bundled mesh name (default stanford-bunny.obj) or a path. Defaults: 20 seeds
// (1..N), 5 rounds, 5 cold rounds, 3 pairs, 200 requests, 4 clients, r = 0.133, uploads in
// 256 KiB chunks (K = 256, the C++ client library's ClientOptions::chunk_bytes; the Python and
// Node clients send 64 KiB).
//
// Child servers are stopped (SIGTERM, then SIGKILL after a bounded wait) on every exit path:
// normal return, Fail(), fatal signals and the --timeout_s alarm; PR_SET_PDEATHSIG covers a
// SIGKILL of this process.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <latch>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_meshes.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "core/mesh/mesh_format.h"
#include "core/mesh/mesh_loader.h"
#include "core/search/executor.h"
#include "core/search/restarts.h"
#include "graspd/v1/graspd.grpc.pb.h"
#include "grpcpp/grpcpp.h"

namespace {

using Clock = std::chrono::steady_clock;
using graspd::bench::Median;
namespace v1 = graspd::v1;

constexpr std::chrono::seconds kStartTimeout{20};
constexpr std::chrono::milliseconds kTermTimeout{5000};
constexpr std::chrono::seconds kCallTimeout{60};
size_t g_chunk_bytes = size_t{256} << 10;  // --chunk_kib

const char* GraspdBinary() {
  const char* binary = std::getenv("GRASPD_BINARY");
  return binary != nullptr && *binary != '\0' ? binary : GRASPD_BINARY;
}

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// CPU seconds the whole machine spent busy so far (all cores), from the first line of /proc/stat:
// minus this process's and the server's, what other jobs took during a measurement.
double MachineBusySeconds() {
  std::ifstream in("/proc/stat");
  std::string cpu;
  double user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
  in >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal;
  return (user + nice + system + irq + softirq + steal) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

std::string LoadAverage() {
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) != 3) return "?";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f %.2f %.2f", load[0], load[1], load[2]);
  return buf;
}

// ------------------------------------------------------------------------------------------
// Child processes. A fixed table of atomics so that signal handlers can read it: every
// function below that a handler calls uses only async-signal-safe calls.
// ------------------------------------------------------------------------------------------

constexpr int kMaxChildren = 4;
std::atomic<pid_t> g_children[kMaxChildren];
// Set by the signal handler: a thread that fails because the handler is stopping the server
// must not exit the process under it.
std::atomic<bool> g_stopping{false};

// The scratch directory and the one server's files in it (one server lives at a time, so the
// names are fixed), kept as plain char arrays so that the handler can unlink them.
char g_dir[256];
char g_port_file[300];
char g_port_tmp[300];  // graspd writes the port here, then renames
char g_log_file[300];

void SetScratchDir(const char* dir) {
  std::snprintf(g_dir, sizeof g_dir, "%s", dir);
  std::snprintf(g_port_file, sizeof g_port_file, "%s/graspd.port", dir);
  std::snprintf(g_port_tmp, sizeof g_port_tmp, "%s/graspd.port.tmp", dir);
  std::snprintf(g_log_file, sizeof g_log_file, "%s/graspd.log", dir);
}

// Async-signal-safe.
void RemoveScratch() {
  for (const char* path : {g_port_file, g_port_tmp, g_log_file}) unlink(path);
  rmdir(g_dir);
}

void RegisterChild(pid_t pid) {
  for (std::atomic<pid_t>& slot : g_children) {
    pid_t expected = 0;
    if (slot.compare_exchange_strong(expected, pid)) return;
  }
  // Unreachable with at most one server alive at a time; kill rather than leak an orphan.
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  std::fprintf(stderr, "service_benchmark: child table full\n");
  std::_Exit(1);
}

void SleepMs(long ms) {
  timespec ts{.tv_sec = ms / 1000, .tv_nsec = (ms % 1000) * 1'000'000};
  nanosleep(&ts, nullptr);
}

// True once `pid` has exited and been reaped (or is not our child any more).
bool Reaped(pid_t pid, int* status) {
  const pid_t r = waitpid(pid, status, WNOHANG);
  return r == pid || (r < 0 && errno == ECHILD);
}

// SIGTERM (graspd drains), a bounded wait, then SIGKILL. Returns the wait status, or -1 if it
// had to be killed. Async-signal-safe.
int TerminateChild(pid_t pid) {
  kill(pid, SIGTERM);
  for (long waited = 0; waited < kTermTimeout.count(); waited += 5) {
    int status = 0;
    if (Reaped(pid, &status)) return status;
    SleepMs(5);
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

// Stops every registered child. exchange() makes each pid handled once even when a handler and
// the main thread race here. Async-signal-safe.
void StopAllChildren() {
  for (std::atomic<pid_t>& slot : g_children) {
    const pid_t pid = slot.exchange(0);
    if (pid > 0) TerminateChild(pid);
  }
}

extern "C" void OnFatalSignal(int signal_number) {
  const char message[] = "service_benchmark: fatal signal or timeout, stopping servers\n";
  ssize_t ignored = write(STDERR_FILENO, message, sizeof message - 1);
  (void)ignored;
  g_stopping = true;
  StopAllChildren();
  RemoveScratch();
  // SA_RESETHAND restored the default action: re-raise so the exit status tells the truth.
  raise(signal_number);
}

void InstallSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = OnFatalSignal;
  action.sa_flags = SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGALRM, SIGABRT, SIGSEGV, SIGBUS, SIGFPE}) {
    sigaction(s, &action, nullptr);
  }
}

// Prints, stops every server and exits 1, keeping the last server's log. Callable from any
// thread.
[[noreturn]] void Fail(const std::string& message) {
  // A call failing because the handler is stopping the server: let the handler finish and
  // re-raise its signal instead.
  while (g_stopping) SleepMs(1000);
  std::fflush(stdout);
  std::fprintf(stderr, "service_benchmark: %s\n", message.c_str());
  StopAllChildren();
  if (access(g_log_file, F_OK) == 0) std::fprintf(stderr, "graspd's log: %s\n", g_log_file);
  std::_Exit(1);
}

// One graspd process and a channel to it. Must be created on the main thread: the child's
// PR_SET_PDEATHSIG fires when the creating *thread* exits, and the main thread lives longest.
class Server {
 public:
  Server(int workers, int queue) : port_file_(g_port_file), log_file_(g_log_file) {
    std::remove(port_file_.c_str());
    std::vector<std::string> args = {GraspdBinary(),          "--address", "127.0.0.1:0",
                                     "--port_file",           port_file_,  "--workers",
                                     std::to_string(workers), "--queue",   std::to_string(queue),
                                     "--grace_seconds",       "2"};
    // Everything the child touches is prepared here: after fork() in a process with gRPC
    // threads, only async-signal-safe calls are allowed until exec.
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    const int log_fd = open(log_file_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd < 0) Fail("cannot create " + log_file_);
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ == 0) {
      // The server dies with us even if we are SIGKILLed; the getppid check closes the race
      // where we died before prctl.
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);
      // One line per request goes to the log, not to our terminal (dup2 drops O_CLOEXEC).
      dup2(log_fd, STDOUT_FILENO);
      dup2(log_fd, STDERR_FILENO);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(log_fd);
    if (pid_ < 0) Fail("fork failed");
    RegisterChild(pid_);

    const auto deadline = Clock::now() + kStartTimeout;
    int port = 0;
    while (true) {
      std::ifstream in(port_file_);
      if (in >> port && port > 0) break;
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        Forget();
        Fail("graspd exited during start-up; see " + log_file_);
      }
      if (Clock::now() >= deadline) Fail("graspd wrote no port file; see " + log_file_);
      SleepMs(5);
    }
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                   grpc::InsecureChannelCredentials());
    if (!channel_->WaitForConnected(std::chrono::system_clock::now() + kStartTimeout)) {
      Fail("cannot connect to graspd on port " + std::to_string(port));
    }
    stub_ = v1::GraspPlanner::NewStub(channel_);
  }
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;
  ~Server() { Stop(); }

  void Stop() {
    if (pid_ <= 0) return;
    stub_.reset();
    channel_.reset();
    const pid_t pid = pid_;
    Forget();
    if (TerminateChild(pid) < 0) {
      std::fprintf(stderr, "service_benchmark: graspd %d needed SIGKILL\n", pid);
    }
    std::remove(port_file_.c_str());
    std::remove(log_file_.c_str());
  }

  v1::GraspPlanner::Stub& stub() { return *stub_; }

  // User + system CPU of the server so far, from /proc (fields 14 and 15 of stat).
  double CpuSeconds() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t paren = stat.rfind(')');
    if (paren == std::string::npos) return 0.0;
    std::istringstream fields(stat.substr(paren + 2));
    std::string field;
    double ticks = 0.0;
    for (int i = 3; i <= 15 && fields >> field; ++i) {
      if (i >= 14) ticks += std::atof(field.c_str());
    }
    return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
  }

 private:
  // Takes the pid out of the table (the caller reaps it).
  void Forget() {
    for (std::atomic<pid_t>& slot : g_children) {
      pid_t expected = pid_;
      slot.compare_exchange_strong(expected, 0);
    }
    pid_ = -1;
  }

  pid_t pid_ = -1;
  std::string port_file_;
  std::string log_file_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::GraspPlanner::Stub> stub_;
};

// ------------------------------------------------------------------------------------------
// Calls
// ------------------------------------------------------------------------------------------

void SetDeadline(grpc::ClientContext* context) {
  context->set_deadline(std::chrono::system_clock::now() + kCallTimeout);
}

std::string UploadOrDie(v1::GraspPlanner::Stub& stub, const std::string& bytes,
                        const std::string& file_name) {
  grpc::ClientContext context;
  SetDeadline(&context);
  v1::UploadMeshResponse response;
  std::unique_ptr<grpc::ClientWriter<v1::UploadMeshRequest>> writer =
      stub.UploadMesh(&context, &response);
  v1::UploadMeshRequest request;
  request.mutable_metadata()->set_file_name(file_name);
  request.mutable_metadata()->set_total_bytes(static_cast<int64_t>(bytes.size()));
  bool ok = writer->Write(request);
  for (size_t offset = 0; ok && offset < bytes.size(); offset += g_chunk_bytes) {
    request.set_chunk(bytes.data() + offset, std::min(g_chunk_bytes, bytes.size() - offset));
    ok = writer->Write(request);
  }
  writer->WritesDone();
  const grpc::Status status = writer->Finish();
  if (!status.ok()) Fail("UploadMesh: " + status.error_message());
  return response.mesh_id();
}

v1::PlanRequest MakePlanRequest(const std::string& mesh_id, uint64_t seed, double r) {
  v1::PlanRequest request;
  request.set_mesh_id(mesh_id);
  request.mutable_parameters()->set_reach_bound(r);  // every other parameter: paper default
  request.set_init_method(v1::INIT_METHOD_RANDOM);
  request.set_restarts(1);
  request.set_seed(seed);
  return request;
}

struct PlanOutcome {
  double seconds = 0.0;  // client wall time from the call to the PlanResult
  int updates = 0;
  v1::PlanResult result;
};

// Reads the whole stream (every LevelUpdate is deserialised, as a real client would).
PlanOutcome PlanOrDie(v1::GraspPlanner::Stub& stub, const v1::PlanRequest& request) {
  grpc::ClientContext context;
  SetDeadline(&context);
  PlanOutcome outcome;
  bool have_result = false;
  const Clock::time_point start = Clock::now();
  std::unique_ptr<grpc::ClientReader<v1::PlanResponse>> reader = stub.Plan(&context, request);
  v1::PlanResponse message;
  while (reader->Read(&message)) {
    if (message.has_result()) {
      outcome.seconds = Seconds(start);
      outcome.result = std::move(*message.mutable_result());
      have_result = true;
    } else {
      ++outcome.updates;
    }
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) Fail("Plan: " + status.error_message());
  if (!have_result) Fail("Plan stream ended without a PlanResult");
  return outcome;
}

std::vector<int32_t> Faces(const v1::Grasp& grasp) {
  return {grasp.faces().begin(), grasp.faces().end()};
}

std::string FacesString(const std::vector<int32_t>& faces) {
  std::string s;
  for (int32_t f : faces) {
    if (!s.empty()) s += ' ';
    s += std::to_string(f);
  }
  return s;
}

// ------------------------------------------------------------------------------------------
// Flags
// ------------------------------------------------------------------------------------------

struct Flags {
  std::string mesh = "stanford-bunny.obj";
  int seeds = 20;
  int rounds = 5;
  int cold_rounds = 5;
  int pairs = 3;
  int requests = 200;
  int clients = 4;
  double r = 0.133;
  std::string only;  // "", "latency", "cache", "throughput" or "upload"
  int timeout_s = 1800;
};

Flags ParseFlags(int argc, char** argv) {
  Flags flags;
  for (int i = 1; i < argc; ++i) {
    std::string name = argv[i];
    std::string value;
    const size_t eq = name.find('=');
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name.resize(eq);
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      Fail("flag " + name + " needs a value");
    }
    auto positive = [&](int* out) {
      *out = std::atoi(value.c_str());
      if (*out < 1) Fail(name + " must be a positive integer");
    };
    if (name == "--mesh") {
      flags.mesh = value;
    } else if (name == "--seeds") {
      positive(&flags.seeds);
    } else if (name == "--rounds") {
      positive(&flags.rounds);
    } else if (name == "--cold_rounds") {
      positive(&flags.cold_rounds);
    } else if (name == "--pairs") {
      positive(&flags.pairs);
    } else if (name == "--requests") {
      positive(&flags.requests);
    } else if (name == "--clients") {
      positive(&flags.clients);
    } else if (name == "--chunk_kib") {
      int kib = 0;
      positive(&kib);
      if (kib > 768) Fail("--chunk_kib must be at most 768 (graspd takes messages up to 1 MiB)");
      g_chunk_bytes = static_cast<size_t>(kib) << 10;
    } else if (name == "--timeout_s") {
      positive(&flags.timeout_s);
    } else if (name == "--r") {
      flags.r = std::atof(value.c_str());
      if (!(flags.r > 0.0)) Fail("--r must be > 0");
    } else if (name == "--only") {
      if (value != "latency" && value != "cache" && value != "throughput" && value != "upload") {
        Fail("--only must be latency, cache, throughput or upload");
      }
      flags.only = value;
    } else {
      Fail("unknown flag " + name + " (see the usage at the top of service_benchmark.cc)");
    }
  }
  return flags;
}

std::string MeshPath(const std::string& name) {
  return name.find('/') != std::string::npos
             ? name
             : std::string(GRASPD_SOURCE_DIR) + "/tests/data/meshes/" + name;
}

std::string ReadFileOrDie(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail("cannot read " + path);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

struct MeshInput {
  std::string bytes;
  std::string file_name;  // sent with the upload: the server guesses the format from it
};

// ------------------------------------------------------------------------------------------
// 1. gRPC vs in-process latency
// ------------------------------------------------------------------------------------------

void MeasureLatency(const Flags& flags, const MeshInput& input) {
  std::printf("\n== 1. Plan latency: gRPC (graspd --workers 1, hierarchy cached) vs in-process\n");
  std::printf("load average %s\n", LoadAverage().c_str());

  // The in-process side does exactly what RunPlan does after the cache lookup: the same bytes
  // loaded with the same format guess, the same hierarchy options, the parameters that
  // SolverParametersFromProto gives for a request that sets only reach_bound, the same
  // RestartOptions, a stop token with the call's deadline, and a single-threaded executor
  // (PoolExecutor on a 1-worker pool runs the one restart on the calling worker). No level
  // callback: building and streaming LevelUpdates is part of what the service costs.
  absl::StatusOr<graspd::LoadedMesh> loaded = graspd::LoadMeshFromBytes(
      input.bytes, {.format = graspd::MeshFormatFromFileName(input.file_name)});
  if (!loaded.ok()) Fail(std::string(loaded.status().message()));
  graspd::SolverParameters params;
  params.reach_bound = flags.r;
  absl::StatusOr<graspd::MeshHierarchy> hierarchy = graspd::MeshHierarchy::Build(
      loaded->mesh, {.coarsening_steps = params.coarsening_steps, .top_faces = params.top_faces});
  if (!hierarchy.ok()) Fail(std::string(hierarchy.status().message()));
  graspd::InlineExecutor executor;
  struct Local {
    double seconds;
    std::vector<int32_t> faces;
    int64_t evaluations;
  };
  auto in_process = [&](uint64_t seed) {
    graspd::StopToken stop(Clock::now() + kCallTimeout);
    const Clock::time_point start = Clock::now();
    absl::StatusOr<graspd::RestartsResult> result = graspd::RunRestarts(
        *hierarchy, params,
        {.init = graspd::InitMethod::kRandom, .seed = seed, .restarts = 1, .stop = &stop},
        executor);
    const double seconds = Seconds(start);
    if (!result.ok()) Fail(std::string(result.status().message()));
    return Local{seconds, result->best().final_grasp.faces,
                 result->best().counters.full_evaluations};
  };

  Server server(/*workers=*/1, /*queue=*/16);
  const std::string mesh_id = UploadOrDie(server.stub(), input.bytes, input.file_name);
  // Warm both sides: the server's hierarchy cache, and first-call costs in both processes.
  PlanOrDie(server.stub(), MakePlanRequest(mesh_id, 1, flags.r));
  in_process(1);

  std::vector<std::vector<double>> local_s(flags.seeds), grpc_s(flags.seeds),
      server_solve_s(flags.seeds);
  std::vector<std::vector<int32_t>> faces(flags.seeds);
  std::vector<int> updates(flags.seeds);
  for (int round = 0; round < flags.rounds; ++round) {
    for (int i = 0; i < flags.seeds; ++i) {
      const uint64_t seed = static_cast<uint64_t>(i + 1);
      const v1::PlanRequest request = MakePlanRequest(mesh_id, seed, flags.r);
      // Alternate which side goes first so slow drift in machine load hits both equally.
      Local local;
      PlanOutcome remote;
      if ((round + i) % 2 == 0) {
        local = in_process(seed);
        remote = PlanOrDie(server.stub(), request);
      } else {
        remote = PlanOrDie(server.stub(), request);
        local = in_process(seed);
      }
      if (!remote.result.hierarchy_from_cache()) Fail("the warmed hierarchy was not cached");
      const std::vector<int32_t> remote_faces = Faces(remote.result.best());
      const int64_t remote_evaluations =
          remote.result.runs_size() == 1 ? remote.result.runs(0).evaluations().full_evaluations()
                                         : -1;
      if (remote_faces != local.faces || remote_evaluations != local.evaluations) {
        Fail("seed " + std::to_string(seed) + ": gRPC faces [" + FacesString(remote_faces) +
             "] / " + std::to_string(remote_evaluations) + " evaluations, in-process [" +
             FacesString(local.faces) + "] / " + std::to_string(local.evaluations) +
             ": not the same work, the comparison would be meaningless");
      }
      local_s[i].push_back(local.seconds);
      grpc_s[i].push_back(remote.seconds);
      server_solve_s[i].push_back(remote.result.solve_seconds());
      faces[i] = local.faces;
      updates[i] = remote.updates;
    }
  }

  std::printf(
      "r=%.3f, paper defaults otherwise, restarts 1, seeds 1..%d, median of %d rounds per "
      "seed\n",
      flags.r, flags.seeds, flags.rounds);
  std::printf("%4s | %10s %10s %14s %12s %7s | %7s %s\n", "seed", "inproc_ms", "grpc_ms",
              "server_solve", "overhead_ms", "ratio", "updates", "faces (identical)");
  std::vector<double> local_med, grpc_med, solve_med, overhead, in_solve, outside, ratio;
  for (int i = 0; i < flags.seeds; ++i) {
    local_med.push_back(Median(local_s[i]));
    grpc_med.push_back(Median(grpc_s[i]));
    solve_med.push_back(Median(server_solve_s[i]));
    overhead.push_back(grpc_med.back() - local_med.back());
    in_solve.push_back(solve_med.back() - local_med.back());
    outside.push_back(grpc_med.back() - solve_med.back());
    ratio.push_back(grpc_med.back() / local_med.back());
    std::printf("%4d | %10.2f %10.2f %14.2f %12.2f %6.3fx | %7d [%s]\n", i + 1,
                1e3 * local_med.back(), 1e3 * grpc_med.back(), 1e3 * solve_med.back(),
                1e3 * overhead.back(), ratio.back(), updates[i], FacesString(faces[i]).c_str());
  }
  std::printf(
      "median in-process %.2f ms, gRPC %.2f ms (server solve_seconds %.2f ms), "
      "overhead %.2f ms\n",
      1e3 * Median(local_med), 1e3 * Median(grpc_med), 1e3 * Median(solve_med),
      1e3 * Median(overhead));
  // Where the overhead is: inside the server's solve_seconds (building and queueing the level
  // updates, a different process's memory) or outside it (queue, transport, the client).
  std::printf(
      "median per-seed overhead split: %.2f ms inside the server's solve, %.2f ms outside\n",
      1e3 * Median(in_solve), 1e3 * Median(outside));
  std::printf("median per-seed ratio gRPC/in-process %.3fx (min %.3f, max %.3f; target <= 1.05)\n",
              Median(ratio), *std::min_element(ratio.begin(), ratio.end()),
              *std::max_element(ratio.begin(), ratio.end()));
  std::printf("load average %s\n", LoadAverage().c_str());
}

// ------------------------------------------------------------------------------------------
// 2. Cached vs uncached
// ------------------------------------------------------------------------------------------

void MeasureCache(const Flags& flags, const MeshInput& input) {
  std::printf("\n== 2. Uncached (fresh server, hierarchy built) vs cached Plan, seed 1\n");
  // The reference for build_ms: the same build in this (warm) process, once per round while
  // the server idles, so a fresh process's first-touch costs show up as the difference.
  absl::StatusOr<graspd::LoadedMesh> loaded = graspd::LoadMeshFromBytes(
      input.bytes, {.format = graspd::MeshFormatFromFileName(input.file_name)});
  if (!loaded.ok()) Fail(std::string(loaded.status().message()));
  const graspd::SolverParameters defaults;
  std::printf("load average %s\n", LoadAverage().c_str());
  std::printf("%5s | %9s | %11s %9s %9s %9s | %9s %9s %9s %9s | %6s | %13s\n", "round", "upload_ms",
              "uncached_ms", "build_ms", "solve_ms", "queue_ms", "cached_ms", "build_ms",
              "solve_ms", "queue_ms", "ratio", "inproc_build");
  std::vector<double> upload, cold, cold_build, cold_solve, cold_queue, warm, warm_build,
      warm_solve, warm_queue, ratio, local_build;
  for (int round = 0; round < flags.cold_rounds; ++round) {
    // A fresh process per round: nothing cached, no hierarchy memory reused, the honest first
    // request a newly scheduled replica would see.
    Server server(/*workers=*/1, /*queue=*/16);
    const Clock::time_point upload_start = Clock::now();
    const std::string mesh_id = UploadOrDie(server.stub(), input.bytes, input.file_name);
    upload.push_back(Seconds(upload_start));
    const v1::PlanRequest request = MakePlanRequest(mesh_id, 1, flags.r);
    const PlanOutcome first = PlanOrDie(server.stub(), request);
    const PlanOutcome second = PlanOrDie(server.stub(), request);
    if (first.result.hierarchy_from_cache() || !second.result.hierarchy_from_cache()) {
      Fail("expected a cache miss, then a hit");
    }
    if (Faces(first.result.best()) != Faces(second.result.best())) {
      Fail("the cached plan gave other faces than the uncached one");
    }
    cold.push_back(first.seconds);
    cold_build.push_back(first.result.build_seconds());
    cold_solve.push_back(first.result.solve_seconds());
    cold_queue.push_back(first.result.queue_seconds());
    warm.push_back(second.seconds);
    warm_build.push_back(second.result.build_seconds());
    warm_solve.push_back(second.result.solve_seconds());
    warm_queue.push_back(second.result.queue_seconds());
    ratio.push_back(first.seconds / second.seconds);
    const Clock::time_point build_start = Clock::now();
    absl::StatusOr<graspd::MeshHierarchy> built = graspd::MeshHierarchy::Build(
        loaded->mesh,
        {.coarsening_steps = defaults.coarsening_steps, .top_faces = defaults.top_faces});
    local_build.push_back(Seconds(build_start));
    if (!built.ok()) Fail(std::string(built.status().message()));
    std::printf(
        "%5d | %9.1f | %11.1f %9.1f %9.2f %9.3f | %9.2f %9.3f %9.2f %9.3f | %5.1fx | %13.1f\n",
        round, 1e3 * upload.back(), 1e3 * cold.back(), 1e3 * cold_build.back(),
        1e3 * cold_solve.back(), 1e3 * cold_queue.back(), 1e3 * warm.back(),
        1e3 * warm_build.back(), 1e3 * warm_solve.back(), 1e3 * warm_queue.back(), ratio.back(),
        1e3 * local_build.back());
  }
  std::printf(
      "median uncached %.1f ms (build %.1f, solve %.2f, queue %.3f), cached %.2f ms (build %.3f, "
      "solve %.2f, queue %.3f), upload %.1f ms\n",
      1e3 * Median(cold), 1e3 * Median(cold_build), 1e3 * Median(cold_solve),
      1e3 * Median(cold_queue), 1e3 * Median(warm), 1e3 * Median(warm_build),
      1e3 * Median(warm_solve), 1e3 * Median(warm_queue), 1e3 * Median(upload));
  std::printf("ratio uncached/cached: %.1fx (of medians), %.1fx (median per round)\n",
              Median(cold) / Median(warm), Median(ratio));
  std::printf("median in-process build of the same hierarchy (warm process): %.1f ms\n",
              1e3 * Median(local_build));
  std::printf("load average %s\n", LoadAverage().c_str());
}

// ------------------------------------------------------------------------------------------
// 3. Throughput, 1 vs 2 workers
// ------------------------------------------------------------------------------------------

struct ThroughputRun {
  double plans_per_second = 0.0;
  double median_latency = 0.0;
  double client_cpu = 0.0;  // this process (client threads + gRPC), seconds
  double server_cpu = 0.0;  // the graspd process, seconds
  double other_cpu = 0.0;   // everything else on the machine (other jobs), seconds
  double wall = 0.0;
};

ThroughputRun RunThroughput(const Flags& flags, const MeshInput& input, int workers,
                            std::vector<std::vector<int32_t>>* faces) {
  // The queue holds every outstanding request (one per client), so nothing is refused.
  Server server(workers, /*queue=*/std::max(64, 2 * flags.clients));
  v1::GraspPlanner::Stub& stub = server.stub();
  const std::string mesh_id = UploadOrDie(stub, input.bytes, input.file_name);
  PlanOrDie(stub, MakePlanRequest(mesh_id, 1, flags.r));  // builds and caches the hierarchy

  std::vector<double> latency(flags.requests);
  std::vector<std::vector<int32_t>> got(flags.requests);
  std::atomic<int> next{0};
  std::latch go(1);
  std::vector<std::thread> clients;
  for (int c = 0; c < flags.clients; ++c) {
    // One shared channel (one HTTP/2 connection), as threads of one client process would use.
    clients.emplace_back([&] {
      go.wait();
      for (int i = next++; i < flags.requests; i = next++) {
        // Distinct seeds, the same set for every server, so each run does the same total work.
        const PlanOutcome out =
            PlanOrDie(stub, MakePlanRequest(mesh_id, static_cast<uint64_t>(1001 + i), flags.r));
        if (!out.result.hierarchy_from_cache()) Fail("throughput plan missed the cache");
        latency[i] = out.seconds;
        got[i] = Faces(out.result.best());
      }
    });
  }
  const double server_cpu_start = server.CpuSeconds();
  const double client_cpu_start = ProcessCpuSeconds();
  const double machine_start = MachineBusySeconds();
  const Clock::time_point start = Clock::now();
  go.count_down();
  for (std::thread& t : clients) t.join();
  ThroughputRun run;
  run.wall = Seconds(start);
  run.client_cpu = ProcessCpuSeconds() - client_cpu_start;
  run.server_cpu = server.CpuSeconds() - server_cpu_start;
  run.other_cpu =
      std::max(0.0, MachineBusySeconds() - machine_start - run.client_cpu - run.server_cpu);
  run.plans_per_second = flags.requests / run.wall;
  run.median_latency = Median(latency);
  // The grasp of a seed must not depend on the worker count: compare with the pair's first run.
  if (faces->empty()) {
    *faces = std::move(got);
  } else if (*faces != got) {
    Fail("the 1- and 2-worker servers planned different grasps for the same seeds");
  }
  return run;
}

// ------------------------------------------------------------------------------------------
// 4. UploadMesh alone
// ------------------------------------------------------------------------------------------

void MeasureUpload(const Flags& flags, const MeshInput& input) {
  std::printf("\n== 4. UploadMesh: a fresh server's first upload, then %d of other bytes\n",
              flags.rounds);
  std::printf("load average %s\n", LoadAverage().c_str());
  std::printf("%6s | %9s %9s | %9s %13s %13s\n", "server", "first_ms", "cpu_ms", "warm_ms",
              "warm_cpu_ms", "client_cpu_ms");
  std::vector<double> first, first_cpu, warm, warm_cpu, client_cpu;
  for (int round = 0; round < flags.cold_rounds; ++round) {
    Server server(/*workers=*/1, /*queue=*/16);
    // Server CPU from /proc (10 ms ticks): per upload for the first, averaged over the warm
    // ones; the client's (this process) from its clock.
    double cpu = server.CpuSeconds();
    Clock::time_point start = Clock::now();
    UploadOrDie(server.stub(), input.bytes, input.file_name);
    first.push_back(Seconds(start));
    first_cpu.push_back(server.CpuSeconds() - cpu);
    std::vector<double> times;
    cpu = server.CpuSeconds();
    const double client = ProcessCpuSeconds();
    for (int k = 0; k < flags.rounds; ++k) {
      const std::string bytes = input.bytes + "\n# graspd upload " + std::to_string(k) + "\n";
      start = Clock::now();
      UploadOrDie(server.stub(), bytes, input.file_name);
      times.push_back(Seconds(start));
    }
    warm.push_back(Median(times));
    warm_cpu.push_back((server.CpuSeconds() - cpu) / flags.rounds);
    client_cpu.push_back((ProcessCpuSeconds() - client) / flags.rounds);
    std::printf("%6d | %9.1f %9.0f | %9.1f %13.1f %13.1f\n", round, 1e3 * first.back(),
                1e3 * first_cpu.back(), 1e3 * warm.back(), 1e3 * warm_cpu.back(),
                1e3 * client_cpu.back());
  }
  std::printf(
      "median first upload %.1f ms (server CPU %.0f ms), warm upload %.1f ms (server CPU %.1f "
      "ms, client CPU %.1f ms)\n",
      1e3 * Median(first), 1e3 * Median(first_cpu), 1e3 * Median(warm), 1e3 * Median(warm_cpu),
      1e3 * Median(client_cpu));
  std::printf("load average %s\n", LoadAverage().c_str());
}

void MeasureThroughput(const Flags& flags, const MeshInput& input) {
  std::printf("\n== 3. Throughput: %d client threads, closed loop, %d cached Plans per run\n",
              flags.clients, flags.requests);
  std::printf("load average %s\n", LoadAverage().c_str());
  // Cores = CPU seconds / wall seconds: how much of the 2 cores the server actually got, and
  // how much other jobs took meanwhile (a 2-worker run can only scale if other_cores ~ 0).
  std::printf("%4s %7s | %8s %9s %10s | %12s %12s %12s %12s\n", "pair", "workers", "wall_s",
              "plans/s", "median_ms", "client_cpu_s", "server_cpu_s", "server_cores",
              "other_cores");
  // Other jobs on this 2-core machine take whole cores for minutes (compilers); a pair in which
  // they took more than this is reported but also set apart, since it measures them, not us.
  constexpr double kQuietOtherCores = 0.25;
  std::vector<double> one, two, ratio, quiet_ratio;
  for (int pair = 0; pair < flags.pairs; ++pair) {
    ThroughputRun runs[2];
    std::vector<std::vector<int32_t>> faces;
    // Alternate the order inside the pair so drift in machine load does not favour one side.
    const int order[2][2] = {{1, 2}, {2, 1}};
    for (int workers : order[pair % 2]) {
      const ThroughputRun run = RunThroughput(flags, input, workers, &faces);
      runs[workers - 1] = run;
      std::printf("%4d %7d | %8.2f %9.2f %10.1f | %12.2f %12.2f %12.2f %12.2f\n", pair, workers,
                  run.wall, run.plans_per_second, 1e3 * run.median_latency, run.client_cpu,
                  run.server_cpu, run.server_cpu / run.wall, run.other_cpu / run.wall);
      std::fflush(stdout);
    }
    one.push_back(runs[0].plans_per_second);
    two.push_back(runs[1].plans_per_second);
    ratio.push_back(runs[1].plans_per_second / runs[0].plans_per_second);
    const bool quiet = runs[0].other_cpu < kQuietOtherCores * runs[0].wall &&
                       runs[1].other_cpu < kQuietOtherCores * runs[1].wall;
    if (quiet) quiet_ratio.push_back(ratio.back());
    std::printf("pair %d ratio 2/1 workers: %.3fx%s\n", pair, ratio.back(),
                quiet ? "" : "  (contended: other jobs took cores)");
  }
  std::printf(
      "median plans/s: 1 worker %.2f, 2 workers %.2f; median ratio %.3fx (min %.3f, max %.3f; "
      "target >= 1.8)\n",
      Median(one), Median(two), Median(ratio), *std::min_element(ratio.begin(), ratio.end()),
      *std::max_element(ratio.begin(), ratio.end()));
  if (!quiet_ratio.empty()) {
    std::printf("median ratio of the %zu of %d pairs where other jobs took < %.2f core: %.3fx\n",
                quiet_ratio.size(), flags.pairs, kQuietOtherCores, Median(quiet_ratio));
  } else {
    std::printf("no pair ran with other jobs below %.2f core\n", kQuietOtherCores);
  }
  std::printf("load average %s\n", LoadAverage().c_str());
}

}  // namespace

int main(int argc, char** argv) {
  InstallSignalHandlers();
  const Flags flags = ParseFlags(argc, argv);
  alarm(static_cast<unsigned>(flags.timeout_s));  // SIGALRM: stop the servers and die

  char dir_template[] = "/tmp/service_benchmark_XXXXXX";
  if (mkdtemp(dir_template) == nullptr) Fail("mkdtemp failed");
  SetScratchDir(dir_template);

  const std::string path = MeshPath(flags.mesh);
  MeshInput input{ReadFileOrDie(path), path.substr(path.rfind('/') + 1)};
  std::printf(
      "service_benchmark: mesh %s (%zu bytes, uploaded in %zu KiB chunks), graspd %s, %u "
      "hardware threads\n",
      path.c_str(), input.bytes.size(), g_chunk_bytes >> 10, GraspdBinary(),
      std::thread::hardware_concurrency());

  if (flags.only.empty() || flags.only == "latency") MeasureLatency(flags, input);
  if (flags.only.empty() || flags.only == "cache") MeasureCache(flags, input);
  if (flags.only.empty() || flags.only == "throughput") MeasureThroughput(flags, input);
  if (flags.only == "upload") MeasureUpload(flags, input);

  StopAllChildren();  // none should be left: every Server stopped at the end of its scope
  RemoveScratch();
  return 0;
}
