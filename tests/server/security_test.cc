// server/security.h: token files and the bearer-token check.
#include "server/security.h"

#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace graspd::server {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

TEST(ParseTokenFileTest, OneTokenPerLineWithCommentsAndBlankLines) {
  absl::StatusOr<std::vector<std::string>> tokens =
      ParseTokenFile("# tokens\n  alpha \r\n\nbeta\n#gamma\n");
  ASSERT_TRUE(tokens.ok()) << tokens.status();
  EXPECT_THAT(*tokens, ElementsAre("alpha", "beta"));
}

TEST(ParseTokenFileTest, RejectsEmptyFilesAndInnerWhitespaceWithoutQuotingTheToken) {
  EXPECT_FALSE(ParseTokenFile("").ok());
  EXPECT_FALSE(ParseTokenFile("# only a comment\n\n").ok());
  const absl::Status status = ParseTokenFile("secret part\n").status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), HasSubstr("line 1"));
  EXPECT_THAT(std::string(status.message()), Not(HasSubstr("secret")));
}

TEST(BearerTokenAuthTest, AcceptsEveryConfiguredTokenAndNothingElse) {
  const BearerTokenAuth auth({"alpha", "beta-token"});
  EXPECT_EQ(auth.size(), 2u);
  EXPECT_TRUE(auth.Check("Bearer alpha").ok());
  EXPECT_TRUE(auth.Check("bearer beta-token").ok());  // the scheme is case-insensitive
  for (const char* wrong : {"Bearer alph", "Bearer alphaa", "Bearer beta", "Bearer ALPHA"}) {
    const absl::Status status = auth.Check(wrong);
    EXPECT_EQ(status.code(), absl::StatusCode::kUnauthenticated) << wrong;
    EXPECT_EQ(status.message(), "invalid token");
  }
}

TEST(BearerTokenAuthTest, MissingOrMalformedMetadataSaysWhatToSend) {
  const BearerTokenAuth auth({"alpha"});
  for (const std::optional<absl::string_view>& value :
       {std::optional<absl::string_view>(), std::optional<absl::string_view>("")}) {
    const absl::Status status = auth.Check(value);
    EXPECT_EQ(status.code(), absl::StatusCode::kUnauthenticated);
    EXPECT_EQ(status.message(),
              "missing bearer token: send metadata 'authorization: Bearer <token>'");
  }
  for (const char* malformed : {"alpha", "Basic alpha", "Bearer "}) {
    const absl::Status status = auth.Check(malformed);
    EXPECT_EQ(status.code(), absl::StatusCode::kUnauthenticated) << malformed;
    EXPECT_THAT(std::string(status.message()), HasSubstr("malformed")) << malformed;
    EXPECT_THAT(std::string(status.message()), Not(HasSubstr("alpha")));
  }
}

}  // namespace
}  // namespace graspd::server
