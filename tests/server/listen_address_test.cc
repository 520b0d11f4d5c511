// ValidateListenAddress: what graspd accepts for --address and --health_address.
#include "server/listen_address.h"

#include "gtest/gtest.h"

namespace graspd::server {
namespace {

TEST(ListenAddress, AcceptsHostPortBracketedIpv6AndUnixSockets) {
  for (const char* address : {"127.0.0.1:50051", "0.0.0.0:0", "localhost:65535", "[::1]:50051",
                              "[::]:0", "unix:/tmp/graspd.sock", "unix-abstract:graspd"}) {
    EXPECT_TRUE(ValidateListenAddress("address", address).ok()) << address;
  }
}

TEST(ListenAddress, RefusesWhatGrpcWouldMisreadNamingTheFlag) {
  struct Case {
    const char* address;
    const char* why;
  };
  for (const Case& c : {Case{"127.0.0.1:99999", "not an integer from 0 to 65535"},
                        Case{"127.0.0.1:65536", "not an integer from 0 to 65535"},
                        Case{"127.0.0.1:-1", "not an integer from 0 to 65535"},
                        Case{"127.0.0.1:80a", "not an integer from 0 to 65535"},
                        Case{"127.0.0.1:", "not an integer from 0 to 65535"},
                        Case{"127.0.0.1:0000050051", "not an integer from 0 to 65535"},
                        Case{"50051", "has no port"}, Case{":50051", "has no host"},
                        Case{"::1:50051", "IPv6 host without brackets"}}) {
    const absl::Status s = ValidateListenAddress("health_address", c.address);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.address;
    EXPECT_NE(s.message().find(c.why), absl::string_view::npos) << s.message();
    EXPECT_NE(s.message().find("--health_address"), absl::string_view::npos) << s.message();
  }
}

}  // namespace
}  // namespace graspd::server
