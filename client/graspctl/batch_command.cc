// graspctl batch: plans every mesh of a folder or a manifest, in-process or on graspd servers,
// appending one JSON row per mesh as it finishes; a rerun resumes. See kBatchHelp.
#include <signal.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <iostream>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "client/graspctl/batch_manifest.h"
#include "client/graspctl/batch_planners.h"
#include "client/graspctl/batch_progress.h"
#include "client/graspctl/batch_results.h"
#include "client/graspctl/commands.h"
#include "client/graspctl/output.h"
#include "client/graspctl/solver_flags.h"

namespace graspd::cli {
namespace {

constexpr const char* kBatchHelp =
    R"(usage: graspctl batch (DIR | --manifest FILE) --out RESULTS.jsonl [--server A,B,C]
                      [--concurrency N] [--progress-every S] [--retries N] [parameters]

Plans a grasp for every mesh of DIR (recursively: every .obj .ply .stl .off .gltf .glb file,
any case, in sorted path order) or of a manifest, and appends one JSON line per mesh to
RESULTS.jsonl as each plan finishes (written and flushed row by row: a crash loses at most the
rows in flight).

  --manifest FILE    JSON Lines, one mesh per line: {"mesh": "path", ...overrides}; relative
                     paths are relative to the manifest's folder. Overrides are the plan
                     parameters below with '_' for '-' (e.g. "r", "contacts", "seed",
                     "restarts", "contact_model", "gamma", "init", "faces": [..], "com": [x,y,z],
                     "budget", "format", "adaptive": false, "certify": true,
                     "certify_seconds", "certify_nodes"). A row with an unknown key or a bad
                     value becomes an error row naming the key; the run goes on.
  --out FILE         the results (created if missing). Each row: "mesh" (path), "mesh_id"
                     (SHA-256 of the file), "parameters" (every parameter that decides the
                     answer), "result" (what graspctl plan --json writes; on a server with its
                     "service" object), "server" (HOST:PORT or "in-process"), "seconds" (wall,
                     retries included), "attempts"; a manifest row also "manifest_line"; a plan
                     that found no reachable grasp also "warning". A mesh that fails
                     (unreadable, not a mesh, a server error) gets "error": {"code":
                     "INVALID_ARGUMENT", "message": ...} instead of "result".
  --server A,B,C     plan on these graspd servers, in turn (round robin); without it, in this
                     process. Also --timeout S (per plan), --tls-ca, --tls-cert, --tls-key and
                     --token-file, as for graspctl plan --server.
  --concurrency N    plans in flight: default 2 per server, or one per core in-process (each
                     in-process plan runs its restarts on one thread)
  --progress-every S off a terminal, a progress line every S seconds (default 5); on one, a
                     progress bar redrawn in place (finished/total, failed, plans/s, ETA)
  --retries N        per mesh (default 8): UNAVAILABLE (server down or restarting, possibly
                     then on the next server) and RESOURCE_EXHAUSTED (its queue is full) are
                     retried after 0.25 s, doubling to at most 8 s; any other error
                     (INVALID_ARGUMENT, FAILED_PRECONDITION, DEADLINE_EXCEEDED...) is the
                     mesh's error row at once

Resuming: a rerun with the same --out skips every mesh whose (path, parameters) already has a
row with a result there; meshes with only error rows are planned again (a retried mesh gets a
new row: the last row of a (mesh, parameters) is the one that counts). A last line cut short by a
crash is removed and its mesh planned again.

Ctrl-C (or SIGTERM) stops starting plans, waits for those in flight and writes their rows, then
prints the summary; a second Ctrl-C exits at once (the rows in flight are lost, nothing else).

Exit code: 0 if every mesh has a result (planned now or before), 1 if some failed or could not
be written (or no --server answered its health check at the start), 2 for a usage error (bad flags, no DIR / manifest, --out not writable), 130 if
interrupted before the end (rerun to resume).

parameters (as for graspctl plan; the defaults of every mesh): --contacts --mu --r --alpha
  --cone-edges --levels --top-faces --eta --no-adaptive --rho --com --reach --max-moved
  --max-candidates --contact-model --gamma --seed --restarts --init --faces --budget
  --budget-evals --format --certify --certify-seconds --certify-nodes (graspctl --help; a
  certified plan's "result" has the "optimality" object of graspctl plan --certify --json)

example:
  graspd --address 127.0.0.1:50051 &
  graspctl batch meshes/ --out grasps.jsonl --server 127.0.0.1:50051 --r 0.133 --restarts 4
)";

std::atomic<bool> g_stop{false};

extern "C" void OnInterrupt(int) {
  if (g_stop.exchange(true)) _exit(130);
  static const char kMessage[] =
      "\ngraspctl batch: stopping: waiting for the plans in flight (Ctrl-C again to quit now)\n";
  (void)!write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
}

// SIGINT and SIGTERM set g_stop while the batch runs; the old handlers come back after.
class InterruptScope {
 public:
  InterruptScope() {
    g_stop.store(false);
    struct sigaction action = {};
    action.sa_handler = OnInterrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~InterruptScope() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ = {};
  struct sigaction old_term_ = {};
};

struct Job {
  BatchInput input;
  absl::StatusOr<PlanSpec> spec = absl::UnknownError("unresolved");
};

int TerminalWidth() {
  struct winsize size = {};
  if (ioctl(STDERR_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  return 80;
}

int Usage(const std::string& message) {
  std::cerr << "graspctl batch: " << message << " (graspctl batch --help)\n";
  return 2;
}

nlohmann::json RowOf(const Job& job, const BatchOutcome& outcome, double seconds) {
  nlohmann::json row = {{"mesh", job.input.mesh}};
  row["mesh_id"] = outcome.mesh_id.empty() ? nlohmann::json() : nlohmann::json(outcome.mesh_id);
  row["parameters"] = job.spec.ok() ? job.spec->json : nlohmann::json();
  if (job.input.line > 0) row["manifest_line"] = job.input.line;
  if (outcome.result.ok()) {
    row["result"] = *outcome.result;
    if (!outcome.warning.empty()) row["warning"] = outcome.warning;
  } else {
    row["error"] = ErrorJson(outcome.result.status());
  }
  row["server"] = outcome.server;
  row["seconds"] = seconds;
  row["attempts"] = outcome.attempts;
  return row;
}

}  // namespace

int RunBatchCommand(const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    if (a == "--help" || a == "-h") {
      std::cout << kBatchHelp;
      return 0;
    }
  }
  std::set<std::string> value_flags = PlanValueFlags();
  value_flags.merge(RemoteValueFlags());
  value_flags.merge(
      std::set<std::string>{"manifest", "out", "concurrency", "progress-every", "retries"});
  auto cl = CommandLine::Parse(args, value_flags, PlanSwitches());
  if (!cl.ok()) return Usage(std::string(cl.status().message()));
  if (cl->positional().size() + (cl->Has("manifest") ? 1 : 0) != 1) {
    return Usage("give one folder or --manifest FILE");
  }
  if (!cl->Has("out") || cl->GetString("out", "").empty()) {
    return Usage("--out RESULTS.jsonl is needed");
  }
  const std::string out = cl->GetString("out", "");
  const PlanFlags base = PlanFlagsOf(*cl);
  if (auto spec = ResolvePlanSpec(base, {}); !spec.ok()) {
    return Usage(std::string(spec.status().message()));
  }
  const bool remote = cl->Has("server");
  const std::vector<std::string> servers =
      remote ? ServerAddresses(*cl) : std::vector<std::string>{};
  if (remote && servers.empty()) return Usage("--server needs HOST:PORT[,HOST:PORT...]");
  auto concurrency =
      cl->GetInt("concurrency", remote ? 2 * static_cast<int64_t>(servers.size())
                                       : std::max(1u, std::thread::hardware_concurrency()));
  auto every = cl->GetDouble("progress-every", 5.0);
  auto retries = cl->GetInt("retries", 8);
  if (!concurrency.ok()) return Usage(std::string(concurrency.status().message()));
  if (!every.ok()) return Usage(std::string(every.status().message()));
  if (!retries.ok()) return Usage(std::string(retries.status().message()));
  if (*concurrency < 1 || *concurrency > 1024) return Usage("--concurrency must be in 1..1024");
  if (!(*every > 0)) return Usage("--progress-every must be above 0 seconds");
  if (*retries < 0 || *retries > 100) return Usage("--retries must be in 0..100");

  absl::StatusOr<std::vector<BatchInput>> inputs = cl->Has("manifest")
                                                       ? ReadManifest(cl->GetString("manifest", ""))
                                                       : ListMeshFolder(cl->positional()[0]);
  if (!inputs.ok()) return Usage(std::string(inputs.status().message()));

  std::unique_ptr<BatchPlanner> planner;
  if (remote) {
    std::vector<client::GraspdClient> clients;
    int serving = 0;
    for (const std::string& address : servers) {
      absl::StatusOr<client::GraspdClient> client = ConnectToServer(*cl, address);
      if (!client.ok()) return Fail("batch", client.status());
      // A wrong address or TLS setting would otherwise cost every mesh its retries.
      absl::StatusOr<std::string> health = client->Health();
      if (health.ok() && *health == "SERVING") {
        ++serving;
      } else {
        std::cerr << "graspctl batch: warning: " << address << " is not serving ("
                  << (health.ok() ? *health : std::string(health.status().message()))
                  << "); its plans will be retried on the others\n";
      }
      clients.push_back(std::move(*client));
    }
    if (serving == 0) {
      std::cerr << "graspctl batch: no server is serving; nothing was planned\n";
      return 1;
    }
    planner = std::make_unique<RemotePlanner>(std::move(clients), static_cast<int>(*retries) + 1,
                                              static_cast<int>(*concurrency));
  } else {
    planner = std::make_unique<InProcessPlanner>(static_cast<int>(*concurrency));
  }

  absl::StatusOr<ResultsScan> scan = ScanResults(out);
  if (!scan.ok()) return Usage(std::string(scan.status().message()));
  if (scan->bad_lines > 0) {
    std::cerr << "graspctl batch: note: " << out << " has " << scan->bad_lines
              << " lines that are not rows; they are left as they are\n";
  }
  if (scan->truncated_tail) {
    std::cerr << "graspctl batch: note: the last line of " << out
              << " was cut short (a crash?); it is removed and its mesh planned again\n";
  }

  // What to plan: every listed mesh without a result row, each (path, parameters) once.
  std::vector<Job> todo;
  std::set<std::string> seen = scan->planned;
  BatchCounts counts;
  int64_t duplicates = 0;
  for (BatchInput& input : *inputs) {
    Job job{.input = std::move(input)};
    if (!job.input.error.ok()) {
      job.spec = job.input.error;
    } else {
      job.spec = ResolvePlanSpec(base, job.input.overrides);
      if (!job.spec.ok() && job.input.line > 0) {
        job.spec = absl::InvalidArgumentError(
            absl::StrCat("manifest ", cl->GetString("manifest", ""), " line ", job.input.line, ": ",
                         job.spec.status().message()));
      }
    }
    if (job.spec.ok()) {
      const std::string key = ResumeKey(job.input.mesh, job.spec->json);
      if (scan->planned.count(key)) {
        ++counts.skipped;
        continue;
      }
      if (!seen.insert(key).second) {
        ++duplicates;
        continue;
      }
    }
    todo.push_back(std::move(job));
  }
  counts.total = static_cast<int64_t>(todo.size());

  absl::StatusOr<std::unique_ptr<ResultsWriter>> writer = ResultsWriter::Open(out, *scan);
  if (!writer.ok()) return Usage(std::string(writer.status().message()));

  std::cerr << "graspctl batch: " << inputs->size() << " meshes, " << counts.skipped
            << " already planned in " << out << ", " << counts.total << " to plan"
            << (duplicates > 0 ? absl::StrCat(" (", duplicates, " duplicate rows left out)") : "")
            << (remote ? absl::StrCat(" on ", servers.size(), " server(s)") : " in-process") << ", "
            << *concurrency << " at a time\n";

  const bool terminal = isatty(STDERR_FILENO) != 0;
  ProgressReporter progress(std::cerr, terminal, *every, TerminalWidth());
  InterruptScope interrupts;
  std::atomic<size_t> next{0};
  std::atomic<int64_t> planned{0}, failed{0}, running_workers{0};
  std::atomic<bool> write_failed{false};
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };

  auto work = [&] {
    while (!g_stop.load() && !write_failed.load()) {
      const size_t i = next.fetch_add(1);
      if (i >= todo.size()) break;
      const Job& job = todo[i];
      const auto mesh_start = std::chrono::steady_clock::now();
      BatchOutcome outcome;
      if (job.spec.ok()) {
        outcome = planner->Plan(job.input.mesh, *job.spec, g_stop);
        if (outcome.abandoned) break;
      } else {
        outcome.result = job.spec.status();
        outcome.server = remote ? "none" : "in-process";  // never sent
      }
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - mesh_start).count();
      if (absl::Status s = (*writer)->Append(RowOf(job, outcome, seconds)); !s.ok()) {
        progress.Note(absl::StrCat("graspctl batch: ", s.message()));
        write_failed.store(true);
        break;
      }
      if (outcome.result.ok()) {
        ++planned;
      } else {
        ++failed;
        const absl::Status& e = outcome.result.status();
        progress.Note(absl::StrCat("graspctl batch: ", job.input.mesh, ": ",
                                   absl::StatusCodeToString(e.code()), ": ", e.message()));
      }
    }
    --running_workers;
  };
  const int workers =
      static_cast<int>(std::min<int64_t>(*concurrency, std::max<int64_t>(1, counts.total)));
  running_workers = workers;
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) threads.emplace_back(work);
  auto snapshot = [&] {
    counts.planned = planned.load();
    counts.failed = failed.load();
    counts.elapsed_seconds = elapsed();
    return counts;
  };
  while (running_workers.load() > 0) {
    progress.Update(snapshot());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (std::thread& t : threads) t.join();
  progress.Finish();
  const BatchCounts final_counts = snapshot();
  std::cout << SummaryLine(final_counts) << std::endl;
  if (final_counts.finished() < final_counts.total && g_stop.load()) {
    std::cerr << "graspctl batch: interrupted; rerun the same command to plan the rest\n";
    return 130;
  }
  return final_counts.failed > 0 || write_failed.load() ? 1 : 0;
}

}  // namespace graspd::cli
