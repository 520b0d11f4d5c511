// graspd: the grasp-planning gRPC server.
//
//   graspd --address 127.0.0.1:50051 --workers 4 --queue 16
//
// SIGINT / SIGTERM drain the server: it stops accepting calls, lets in-flight ones finish
// within --grace_seconds (then cancels them), and exits 0.
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/health_check_service_interface.h"
#include "proto/linked_descriptors.h"
#include "server/grasp_planner_service.h"
#include "server/hierarchy_cache.h"
#include "server/mesh_store.h"
#include "server/worker_pool.h"

ABSL_FLAG(std::string, address, "127.0.0.1:50051",
          "host:port to listen on; port 0 picks a free port (see --port_file)");
ABSL_FLAG(int, workers, static_cast<int>(std::thread::hardware_concurrency()),
          "worker threads that load meshes, build hierarchies and solve");
ABSL_FLAG(int, queue, 16, "requests that may wait for a worker before RESOURCE_EXHAUSTED");
ABSL_FLAG(int64_t, cache_bytes, int64_t{512} << 20, "bytes of built hierarchies kept (LRU)");
ABSL_FLAG(int64_t, mesh_bytes, int64_t{256} << 20, "bytes of decoded meshes kept (LRU)");
ABSL_FLAG(int64_t, max_upload_bytes, int64_t{64} << 20, "largest accepted upload, bytes");
ABSL_FLAG(int64_t, max_inline_bytes, int64_t{4} << 20,
          "largest mesh accepted inline in a PlanRequest, bytes");
ABSL_FLAG(std::string, port_file, "", "if set, the bound port is written to this file");
ABSL_FLAG(double, grace_seconds, 10.0,
          "on SIGINT/SIGTERM, how long in-flight calls may run before they are cancelled");

namespace {

bool WritePortFile(const std::string& path, int port) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << port << "\n";
    if (!out.good()) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);

  // Signals are taken by one thread with sigwait (Server::Shutdown must not run in a handler);
  // block them before any other thread starts so every thread inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  using graspd::server::GraspPlannerService;
  graspd::server::WorkerPool pool(
      {.threads = std::max(1, absl::GetFlag(FLAGS_workers)),
       .queue_capacity = static_cast<size_t>(std::max(0, absl::GetFlag(FLAGS_queue)))});
  graspd::server::MeshStore meshes({.capacity_bytes = static_cast<size_t>(
                                        std::max<int64_t>(0, absl::GetFlag(FLAGS_mesh_bytes)))});
  graspd::server::HierarchyCache hierarchies(
      static_cast<size_t>(std::max<int64_t>(0, absl::GetFlag(FLAGS_cache_bytes))));
  GraspPlannerService service(
      &meshes, &hierarchies, &pool,
      {.max_upload_bytes =
           static_cast<size_t>(std::max<int64_t>(0, absl::GetFlag(FLAGS_max_upload_bytes))),
       .max_inline_bytes =
           static_cast<size_t>(std::max<int64_t>(0, absl::GetFlag(FLAGS_max_inline_bytes)))});

  // Keeps graspd.proto and health.proto linked in so reflection can describe both.
  for (const google::protobuf::FileDescriptor* file : graspd::proto::LinkedFileDescriptors()) {
    (void)file;
  }
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();

  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(absl::GetFlag(FLAGS_address), grpc::InsecureServerCredentials(), &port);
  builder.SetMaxReceiveMessageSize(static_cast<int>(
      std::min<int64_t>(absl::GetFlag(FLAGS_max_inline_bytes) + (1 << 20), int64_t{1} << 30)));
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    std::cerr << "graspd: cannot listen on " << absl::GetFlag(FLAGS_address) << "\n";
    pool.Shutdown();
    return 1;
  }
  const std::string port_file = absl::GetFlag(FLAGS_port_file);
  if (!port_file.empty() && !WritePortFile(port_file, port)) {
    std::cerr << "graspd: cannot write " << port_file << "\n";
    server->Shutdown();
    pool.Shutdown();
    return 1;
  }
  std::cerr << "graspd listening on port " << port << " (" << pool.threads() << " workers)"
            << std::endl;

  std::thread signal_thread([&] {
    int signal_number = 0;
    sigwait(&signals, &signal_number);
    std::cerr << "graspd: signal " << signal_number << ", draining" << std::endl;
    if (grpc::HealthCheckServiceInterface* health = server->GetHealthCheckService()) {
      health->Shutdown();  // NOT_SERVING while draining
    }
    const auto grace = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::duration<double>(absl::GetFlag(FLAGS_grace_seconds)));
    const auto drain_start = std::chrono::steady_clock::now();
    server->Shutdown(std::chrono::system_clock::now() + grace);
    std::cerr
        << "graspd: drained in "
        << std::chrono::duration<double>(std::chrono::steady_clock::now() - drain_start).count()
        << " s" << std::endl;
  });
  server->Wait();
  signal_thread.join();
  pool.Shutdown();
  server.reset();  // before the service it serves
  std::cerr << "graspd: stopped" << std::endl;
  return 0;
}
