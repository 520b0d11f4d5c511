#include "core/mesh/io/text_lines.h"

#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace graspd {
namespace {

using ::testing::ElementsAre;

std::vector<std::string> Lines(absl::string_view text, std::vector<int64_t>* numbers = nullptr) {
  TextLines lines(text);
  std::vector<std::string> out;
  for (absl::string_view line; lines.Next(&line);) {
    out.emplace_back(line);
    if (numbers != nullptr) numbers->push_back(lines.line_number());
  }
  return out;
}

TEST(TextLinesTest, LinesEndAtLfCrlfOrCr) {
  std::vector<int64_t> numbers;
  EXPECT_THAT(Lines("a\nb\r\nc\rd", &numbers), ElementsAre("a", "b", "c", "d"));
  EXPECT_THAT(numbers, ElementsAre(1, 2, 3, 4));
  EXPECT_THAT(Lines("a\n\nb\n"), ElementsAre("a", "", "b"));
  EXPECT_THAT(Lines("a\r\r\nb"), ElementsAre("a", "", "b"));
  EXPECT_THAT(Lines(""), ElementsAre());
}

TEST(TextLinesTest, AByteOrderMarkBeforeTheFirstLineIsSkipped) {
  EXPECT_THAT(Lines("\xEF\xBB\xBFv 1\nf"), ElementsAre("v 1", "f"));
  // Only at the start: elsewhere it is content.
  EXPECT_THAT(Lines("a\n\xEF\xBB\xBF"), ElementsAre("a", "\xEF\xBB\xBF"));
}

TEST(TextLinesTest, RestIsWhatIsNotYetReturned) {
  TextLines lines("one\r\ntwo\n");
  absl::string_view line;
  ASSERT_TRUE(lines.Next(&line));
  EXPECT_EQ(lines.rest(), "two\n");
}

TEST(LineTokensTest, TokensAreSeparatedByBlanks) {
  LineTokens tokens(" \tv  1.5\f-2 \v3 ");
  std::vector<std::string> out;
  for (absl::string_view token; tokens.Next(&token);) out.emplace_back(token);
  EXPECT_THAT(out, ElementsAre("v", "1.5", "-2", "3"));
  EXPECT_TRUE(tokens.AtEnd());
}

TEST(LineTokensTest, RestStartsAtTheNextToken) {
  LineTokens tokens("solid my part ");
  absl::string_view token;
  ASSERT_TRUE(tokens.Next(&token));
  EXPECT_EQ(tokens.Rest(), "my part ");
  EXPECT_FALSE(tokens.AtEnd());
}

TEST(WithoutCommentTest, CutsAtTheFirstHash) {
  EXPECT_EQ(WithoutComment("v 1 2 3 # corner"), "v 1 2 3 ");
  EXPECT_EQ(WithoutComment("# all comment"), "");
  EXPECT_EQ(WithoutComment("f 1 2 3"), "f 1 2 3");
}

TEST(PrintableTest, EscapesControlBytesAndShortensLongTokens) {
  EXPECT_EQ(Printable("1.5"), "1.5");
  EXPECT_EQ(Printable(absl::string_view("1\0o\x02\xff", 5)), "1\\x00o\\x02\\xff");
  EXPECT_EQ(Printable(std::string(50, 'n')), std::string(40, 'n') + "...");
}

}  // namespace
}  // namespace graspd
