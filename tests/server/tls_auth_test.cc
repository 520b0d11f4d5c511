// graspd's transport security against the real binary: bearer tokens (--auth_token_file,
// $GRASPD_AUTH_TOKEN) on every GraspPlanner RPC with health left open, TLS (--tls_cert_file,
// --tls_key_file) and mutual TLS (--tls_client_ca_file), tokens kept out of the log, and the
// start-up checks of the security flags. Certificates are made per test by
// tests/make_test_certs.sh (the openssl CLI) in a temporary directory.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "client/graspd_client/graspd_client.h"
#include "gmock/gmock.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "tests/graspd_process.h"
#include "tests/test_certs.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using client::ChannelSecurity;
using client::ClientOptions;
using client::GraspdClient;
using client::MeshSource;
using testing::GraspdProcess;
using ::testing::HasSubstr;

constexpr char kToken[] = "s3cr3t-token-4f1b9d2e";
constexpr char kSecondToken[] = "another-token-77a0c3";
constexpr char kWrongToken[] = "wrong-token-0000";

class TlsAuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(testing::MakeTestCerts("tls_auth", &dir_));
    token_file_ = dir_ + "/tokens";
    std::ofstream(token_file_) << "# test tokens\n" << kToken << "\n\n  " << kSecondToken << "\n";
  }
  void TearDown() override { testing::RemoveTestCerts(dir_); }

  std::string File(const std::string& name) const { return dir_ + "/" + name; }
  std::vector<std::string> TlsFlags() const {
    return {"--tls_cert_file", File("server.pem"), "--tls_key_file", File("server.key")};
  }

  static MeshSource Cube() {
    absl::StatusOr<MeshSource> mesh =
        MeshSource::FromFile(testing::TestDataPath("meshes/cube.obj"));
    EXPECT_TRUE(mesh.ok()) << mesh.status();
    return *mesh;
  }

  // A client of `server` over `security`, sending `token` (empty: none).
  static GraspdClient Client(const GraspdProcess& server, const ChannelSecurity& security,
                             const std::string& token) {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> channel =
        client::CreateChannel(server.address(), security);
    EXPECT_TRUE(channel.ok()) << channel.status();
    return GraspdClient(*channel, server.address(),
                        {.timeout = std::chrono::seconds(20), .auth_token = token});
  }

  static v1::PlanRequest CubePlan() {
    v1::PlanRequest request;
    request.mutable_parameters()->set_coarsening_steps(1);
    return request;
  }

  // Runs graspd with `args` (plus a free port) to its exit; its exit code, stderr in *log.
  int RunToExit(const std::vector<std::string>& args, std::string* log) const {
    std::string command =
        std::string("'") + graspd::testing::GraspdBinary() + "' --address 127.0.0.1:0";
    for (const std::string& arg : args) command += " '" + arg + "'";
    const std::string log_file = File("exit.log");
    command += " 2>'" + log_file + "' </dev/null";
    const int status = std::system(command.c_str());
    std::ifstream in(log_file);
    log->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::string dir_;
  std::string token_file_;
};

TEST_F(TlsAuthTest, WithoutTokenEveryRpcIsUnauthenticatedButHealthServes) {
  GraspdProcess server;
  ASSERT_TRUE(server.Start({"--workers", "1", "--auth_token_file", token_file_}));
  const GraspdClient client = Client(server, {}, "");
  const MeshSource cube = Cube();

  const auto expect_missing = [](const absl::Status& status, const char* rpc) {
    EXPECT_EQ(status.code(), absl::StatusCode::kUnauthenticated) << rpc << ": " << status;
    EXPECT_THAT(std::string(status.message()),
                HasSubstr("missing bearer token: send metadata 'authorization: Bearer <token>'"))
        << rpc;
  };
  expect_missing(client.Upload(cube).status(), "UploadMesh");
  v1::PlanRequest plan = CubePlan();
  plan.set_mesh_id(cube.id());
  expect_missing(client.PlanAsIs(plan).status(), "Plan");
  v1::EvaluateGraspRequest evaluate;
  evaluate.mutable_faces()->set_mesh_id(cube.id());
  for (int face : {0, 4, 8}) evaluate.mutable_faces()->add_faces(face);
  expect_missing(client.Evaluate(evaluate).status(), "EvaluateGrasp");
  expect_missing(client.GetMesh(cube.id()).status(), "GetMesh");
  expect_missing(client.GetServerStats().status(), "GetServerStats");

  // Health is for probes, which cannot send tokens.
  absl::StatusOr<std::string> health = client.Health();
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, "SERVING");
  health = client.Health("graspd.v1.GraspPlanner");
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, "SERVING");
}

TEST_F(TlsAuthTest, WrongTokenIsUnauthenticated) {
  GraspdProcess server;
  ASSERT_TRUE(server.Start({"--workers", "1", "--auth_token_file", token_file_}));
  const GraspdClient client = Client(server, {}, kWrongToken);
  for (const absl::Status& status :
       {client.Upload(Cube()).status(), client.GetServerStats().status(),
        client.Plan(Cube(), CubePlan()).status()}) {
    EXPECT_EQ(status.code(), absl::StatusCode::kUnauthenticated) << status;
    EXPECT_EQ(status.message(), "invalid token");
  }
  // A prefix of a valid token is no better.
  const GraspdClient prefix = Client(server, {}, std::string(kToken).substr(0, 6));
  EXPECT_EQ(prefix.GetServerStats().status().code(), absl::StatusCode::kUnauthenticated);
}

TEST_F(TlsAuthTest, RightTokenPlansAndEveryTokenOfTheFileCounts) {
  GraspdProcess server;
  ASSERT_TRUE(server.Start({"--workers", "1", "--auth_token_file", token_file_}));
  for (const char* token : {kToken, kSecondToken}) {
    const GraspdClient client = Client(server, {}, token);
    absl::StatusOr<client::PlanOutcome> plan = client.Plan(Cube(), CubePlan());
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_EQ(plan->result.mesh_id(), Cube().id());
    EXPECT_TRUE(client.GetMesh(Cube().id()).ok());
    EXPECT_TRUE(client.GetServerStats().ok());
  }
}

TEST_F(TlsAuthTest, TokenFromTheEnvironment) {
  ASSERT_EQ(setenv("GRASPD_AUTH_TOKEN", kSecondToken, 1), 0);
  GraspdProcess server;
  const ::testing::AssertionResult started = server.Start({"--workers", "1"});
  unsetenv("GRASPD_AUTH_TOKEN");
  ASSERT_TRUE(started);
  EXPECT_EQ(Client(server, {}, "").GetServerStats().status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_TRUE(Client(server, {}, kSecondToken).GetServerStats().ok());
}

TEST_F(TlsAuthTest, TokensAndMeshesNeverReachTheLog) {
  GraspdProcess server;
  ASSERT_TRUE(server.Start({"--workers", "1", "--auth_token_file", token_file_},
                           /*capture_log=*/true));
  EXPECT_FALSE(Client(server, {}, kWrongToken).Plan(Cube(), CubePlan()).ok());
  EXPECT_FALSE(Client(server, {}, "").Upload(Cube()).ok());
  ASSERT_TRUE(Client(server, {}, kToken).Plan(Cube(), CubePlan()).ok());
  const int status = server.SignalAndWait(SIGTERM);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  const std::string log = server.Log();
  EXPECT_THAT(log, HasSubstr("status=UNAUTHENTICATED"));
  EXPECT_THAT(log, HasSubstr("error=\"invalid token\""));
  EXPECT_THAT(log, HasSubstr("bearer token required"));
  for (const char* secret : {kToken, kSecondToken, kWrongToken}) {
    EXPECT_FALSE(absl::StrContains(log, secret)) << secret << " in\n" << log;
  }
  EXPECT_FALSE(absl::StrContains(log, "Bearer s3")) << log;
  // The cube's OBJ text (its first vertex line) is not in the log either.
  EXPECT_FALSE(absl::StrContains(log, "\nv ")) << log;
}

TEST_F(TlsAuthTest, TlsWithTheRightCaPlansAndTheWrongCaFailsTheHandshake) {
  GraspdProcess server;
  std::vector<std::string> flags = TlsFlags();
  flags.insert(flags.end(), {"--workers", "1", "--auth_token_file", token_file_});
  ASSERT_TRUE(server.Start(flags));

  const GraspdClient right = Client(server, {.ca_file = File("ca.pem")}, kToken);
  absl::StatusOr<client::PlanOutcome> plan = right.Plan(Cube(), CubePlan());
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(plan->uploaded);
  // TLS alone does not replace the token.
  EXPECT_EQ(Client(server, {.ca_file = File("ca.pem")}, "").GetServerStats().status().code(),
            absl::StatusCode::kUnauthenticated);

  const absl::Status wrong_ca =
      Client(server, {.ca_file = File("other-ca.pem")}, kToken).GetServerStats().status();
  EXPECT_EQ(wrong_ca.code(), absl::StatusCode::kUnavailable) << wrong_ca;
  EXPECT_THAT(std::string(wrong_ca.message()), HasSubstr("TLS with graspd"));
  // Nor does a plaintext client get through, even to health.
  EXPECT_EQ(Client(server, {}, kToken).Health().status().code(), absl::StatusCode::kUnavailable);
}

TEST_F(TlsAuthTest, MutualTlsNeedsAClientCertificateFromTheTrustedCa) {
  GraspdProcess server;
  std::vector<std::string> flags = TlsFlags();
  flags.insert(flags.end(), {"--workers", "1", "--tls_client_ca_file", File("ca.pem"),
                             "--auth_token_file", token_file_});
  ASSERT_TRUE(server.Start(flags));

  const absl::Status no_cert =
      Client(server, {.ca_file = File("ca.pem")}, kToken).GetServerStats().status();
  EXPECT_EQ(no_cert.code(), absl::StatusCode::kUnavailable) << no_cert;
  const absl::Status other_cert = Client(server,
                                         {.ca_file = File("ca.pem"),
                                          .cert_file = File("other-client.pem"),
                                          .key_file = File("other-client.key")},
                                         kToken)
                                      .GetServerStats()
                                      .status();
  EXPECT_EQ(other_cert.code(), absl::StatusCode::kUnavailable) << other_cert;

  const GraspdClient client = Client(
      server,
      {.ca_file = File("ca.pem"), .cert_file = File("client.pem"), .key_file = File("client.key")},
      kToken);
  absl::StatusOr<client::PlanOutcome> plan = client.Plan(Cube(), CubePlan());
  ASSERT_TRUE(plan.ok()) << plan.status();
  absl::StatusOr<std::string> health = client.Health();
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, "SERVING");
}

// A free 127.0.0.1 port (bound and released: another process could take it meanwhile).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(addr);
  int port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &length) == 0) {
    port = ntohs(addr.sin_port);
  }
  close(fd);
  return port;
}

TEST_F(TlsAuthTest, HealthAddressServesPlaintextHealthOnlyNextToMutualTls) {
  const int health_port = FreePort();
  ASSERT_GT(health_port, 0);
  const std::string health_address = "127.0.0.1:" + std::to_string(health_port);
  GraspdProcess server;
  std::vector<std::string> flags = TlsFlags();
  flags.insert(flags.end(), {"--workers", "1", "--tls_client_ca_file", File("ca.pem"),
                             "--auth_token_file", token_file_, "--health_address", health_address});
  ASSERT_TRUE(server.Start(flags, /*capture_log=*/true));

  // What a kubelet gRPC probe does: plaintext, no token, no certificate.
  const GraspdClient probe(grpc::CreateChannel(health_address, grpc::InsecureChannelCredentials()),
                           health_address, {.timeout = std::chrono::seconds(20)});
  for (const char* service : {"", "graspd.v1.GraspPlanner"}) {
    absl::StatusOr<std::string> health = probe.Health(service);
    ASSERT_TRUE(health.ok()) << health.status();
    EXPECT_EQ(*health, "SERVING");
  }
  // The planner is not on that port, with or without a token.
  const GraspdClient sneaky(grpc::CreateChannel(health_address, grpc::InsecureChannelCredentials()),
                            health_address,
                            {.timeout = std::chrono::seconds(20), .auth_token = kToken});
  EXPECT_EQ(sneaky.GetServerStats().status().code(), absl::StatusCode::kUnimplemented);
  EXPECT_THAT(server.Log(), HasSubstr("health (plaintext, no token) on port"));

  const int status = server.SignalAndWait(SIGTERM);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << server.Log();
}

TEST_F(TlsAuthTest, BadSecurityFlagsExit2WithAMessage) {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--tls_cert_file", File("server.pem")}, "--tls_cert_file and --tls_key_file go together"},
      {{"--tls_key_file", File("server.key")}, "--tls_cert_file and --tls_key_file go together"},
      {{"--tls_cert_file", File("missing.pem"), "--tls_key_file", File("server.key")},
       "--tls_cert_file: cannot read " + File("missing.pem")},
      {{"--tls_cert_file", File("server.pem"), "--tls_key_file", File("client.key")},
       "is not the private key of --tls_cert_file"},
      {{"--tls_cert_file", File("tokens"), "--tls_key_file", File("server.key")},
       "--tls_cert_file holds no PEM certificate"},
      {{"--tls_cert_file", File("server.pem"), "--tls_key_file", File("server.pem")},
       "--tls_key_file holds no (unencrypted) PEM private key"},
      {{"--tls_client_ca_file", File("ca.pem")}, "--tls_client_ca_file (mutual TLS) needs TLS"},
      {{"--tls_cert_file", File("server.pem"), "--tls_key_file", File("server.key"),
        "--tls_client_ca_file", File("tokens")},
       "--tls_client_ca_file holds no PEM certificate"},
      {{"--auth_token_file", File("missing-tokens")}, "--auth_token_file: cannot read"},
      {{"--auth_token_file", File("empty-tokens")}, "holds no token"},
      {{"--max_concurrent_streams", "0"}, "--max_concurrent_streams = 0 is out of range"},
      {{"--keepalive_seconds", "0"}, "--keepalive_seconds = 0 is out of range"},
      {{"--keepalive_timeout_seconds", "0"}, "--keepalive_timeout_seconds = 0 is out of range"},
      {{"--max_connection_idle_seconds", "-1"}, "--max_connection_idle_seconds = -1"},
      // gRPC itself would listen on 99999 mod 65536 = 34463.
      {{"--address", "127.0.0.1:99999"}, "--address = \"127.0.0.1:99999\" has a port that is"},
      {{"--health_address", "localhost"}, "--health_address = \"localhost\" has no port"},
  };
  std::ofstream(File("empty-tokens")) << "# nothing here\n\n";
  for (const Case& c : cases) {
    std::string log;
    EXPECT_EQ(RunToExit(c.args, &log), 2) << c.args[0] << ": " << log;
    EXPECT_THAT(log, HasSubstr(c.message)) << c.args[0];
    EXPECT_FALSE(absl::StrContains(log, kToken)) << log;
  }
}

TEST_F(TlsAuthTest, LimitAndKeepaliveFlagsAreAccepted) {
  GraspdProcess server;
  ASSERT_TRUE(
      server.Start({"--workers", "1", "--max_concurrent_streams", "4", "--keepalive_seconds", "1",
                    "--keepalive_timeout_seconds", "1", "--max_connection_idle_seconds", "1"}));
  const GraspdClient client = Client(server, {}, "");
  ASSERT_TRUE(client.Plan(Cube(), CubePlan()).ok());
  // Idle past --max_connection_idle_seconds: the server closes the connection and the
  // channel reconnects on the next call by itself.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  absl::StatusOr<client::PlanOutcome> again = client.Plan(Cube(), CubePlan());
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_FALSE(again->uploaded);
}

}  // namespace
}  // namespace graspd
