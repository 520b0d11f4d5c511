// graspctl against a graspd with mutual TLS and a bearer token: --tls-ca, --tls-cert,
// --tls-key, --token-file (and $GRASPD_TOKEN) on the remote subcommands, health included.

#include <cstdlib>
#include <fstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/cli/run_graspctl.h"
#include "tests/graspd_process.h"
#include "tests/test_certs.h"
#include "tests/test_support.h"

namespace graspd {
namespace {

using ::graspd::testing::GraspdProcess;
using ::graspd::testing::RunGraspctl;
using ::graspd::testing::TestDataPath;
using ::testing::HasSubstr;

constexpr char kToken[] = "graspctl-test-token-9c2e";

class GraspctlTlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(::graspd::testing::MakeTestCerts("graspctl_tls", &dir_));
    std::ofstream(dir_ + "/token") << kToken << "\n";
    ASSERT_TRUE(server_.Start({"--workers", "1", "--tls_cert_file", dir_ + "/server.pem",
                               "--tls_key_file", dir_ + "/server.key", "--tls_client_ca_file",
                               dir_ + "/ca.pem", "--auth_token_file", dir_ + "/token"}));
  }
  void TearDown() override { ::graspd::testing::RemoveTestCerts(dir_); }

  std::string Server() const { return " --server " + server_.address() + " --timeout 20"; }
  std::string Tls() const {
    return " --tls-ca " + dir_ + "/ca.pem --tls-cert " + dir_ + "/client.pem --tls-key " + dir_ +
           "/client.key";
  }
  std::string Token() const { return " --token-file " + dir_ + "/token"; }

  std::string dir_;
  GraspdProcess server_;
};

TEST_F(GraspctlTlsTest, EveryRemoteSubcommandWorksWithCertificatesAndToken) {
  const std::string mesh = TestDataPath("meshes/cube.obj");
  const auto plan = RunGraspctl("plan " + mesh + " --levels 1" + Server() + Tls() + Token());
  ASSERT_EQ(plan.exit_code, 0) << plan.text;
  EXPECT_THAT(plan.text, HasSubstr("mesh uploaded"));
  for (const std::string& command :
       {"upload " + mesh, "info " + mesh, "evaluate " + mesh + " --faces 0,4,8",
        std::string("stats"), std::string("health")}) {
    const auto out = RunGraspctl(command + Server() + Tls() + Token());
    EXPECT_EQ(out.exit_code, 0) << command << ": " << out.text;
  }
  // The token may also come from the environment.
  ASSERT_EQ(setenv("GRASPD_TOKEN", kToken, 1), 0);
  const auto env = RunGraspctl("stats" + Server() + Tls());
  unsetenv("GRASPD_TOKEN");
  EXPECT_EQ(env.exit_code, 0) << env.text;
}

TEST_F(GraspctlTlsTest, MissingTokenOrWrongCaFailsWithAClearMessage) {
  const auto no_token = RunGraspctl("stats" + Server() + Tls());
  EXPECT_NE(no_token.exit_code, 0);
  EXPECT_THAT(no_token.text, HasSubstr("missing bearer token"));
  // Health needs no token (probes), but still the handshake.
  const auto health = RunGraspctl("health" + Server() + Tls());
  EXPECT_EQ(health.exit_code, 0) << health.text;

  const auto wrong_ca =
      RunGraspctl("stats" + Server() + " --tls-ca " + dir_ + "/other-ca.pem --tls-cert " + dir_ +
                  "/client.pem --tls-key " + dir_ + "/client.key" + Token());
  EXPECT_NE(wrong_ca.exit_code, 0);
  EXPECT_THAT(wrong_ca.text, HasSubstr("TLS with graspd"));
  const auto plaintext = RunGraspctl("health" + Server());
  EXPECT_NE(plaintext.exit_code, 0) << plaintext.text;

  const auto half = RunGraspctl("stats" + Server() + " --tls-ca " + dir_ + "/ca.pem --tls-cert " +
                                dir_ + "/client.pem" + Token());
  EXPECT_NE(half.exit_code, 0);
  EXPECT_THAT(half.text, HasSubstr("--tls-cert and --tls-key go together"));
  const auto no_file = RunGraspctl("stats" + Server() + Tls() + " --token-file " + dir_ + "/nope");
  EXPECT_NE(no_file.exit_code, 0);
  EXPECT_THAT(no_file.text, HasSubstr("cannot read the token file"));
}

}  // namespace
}  // namespace graspd
