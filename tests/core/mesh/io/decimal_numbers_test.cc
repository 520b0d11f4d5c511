#include "core/mesh/io/decimal_numbers.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>

#include "gtest/gtest.h"

namespace graspd {
namespace {

uint64_t Bits(double x) {
  uint64_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  return bits;
}

TEST(DecimalNumbersTest, SeventeenSignificantDigitsRoundTripBitForBit) {
  std::mt19937_64 random(15);
  int checked = 0;
  for (int i = 0; i < 100000; ++i) {
    double x;
    const uint64_t bits = random();
    std::memcpy(&x, &bits, sizeof(x));
    if (!std::isfinite(x)) continue;
    char text[40];
    std::snprintf(text, sizeof(text), "%.17g", x);
    const std::optional<double> parsed = ParseDecimal(text);
    ASSERT_TRUE(parsed) << text;
    ASSERT_EQ(Bits(*parsed), Bits(x)) << text;
    ++checked;
  }
  EXPECT_GT(checked, 99000);
}

TEST(DecimalNumbersTest, DecimalsAreCorrectlyRounded) {
  // 0.1 + 0.2 style decimals, and a halfway case strtod-less parsers get wrong.
  EXPECT_EQ(*ParseDecimal("0.1"), 0.1);
  EXPECT_EQ(*ParseDecimal("16.104799"), 16.104799);
  EXPECT_EQ(*ParseDecimal("9007199254740993"), 9007199254740992.0);  // ties to even
  EXPECT_EQ(*ParseDecimal("2.2250738585072011e-308"), 2.2250738585072011e-308);
}

TEST(DecimalNumbersTest, AcceptsSignsExponentsAndSpecialValues) {
  EXPECT_EQ(*ParseDecimal("+1.5"), 1.5);
  EXPECT_EQ(*ParseDecimal("-1.5e3"), -1500.0);
  EXPECT_EQ(*ParseDecimal("1E-2"), 0.01);
  EXPECT_EQ(*ParseDecimal(".5"), 0.5);
  EXPECT_TRUE(std::signbit(*ParseDecimal("-0")));
  EXPECT_TRUE(std::isinf(*ParseDecimal("inf")));
  EXPECT_TRUE(std::isnan(*ParseDecimal("nan")));
}

TEST(DecimalNumbersTest, RejectsPartialNumbersAndOutOfRangeMagnitudes) {
  for (const char* bad : {"", "+", "-", "1e", "1.0x", "0x10", "1,5", "++1", "+-1", "1 2", "e5",
                          "1e400", "-1e400", "1e-400"}) {
    EXPECT_FALSE(ParseDecimal(bad)) << "`" << bad << "`";
  }
}

TEST(DecimalNumbersTest, IntegersAreWholeTokens) {
  EXPECT_EQ(*ParseInteger("42"), 42);
  EXPECT_EQ(*ParseInteger("+42"), 42);
  EXPECT_EQ(*ParseInteger("-7"), -7);
  EXPECT_EQ(*ParseInteger("9223372036854775807"), INT64_MAX);
  for (const char* bad : {"", "1.0", "1e3", "12a", "9223372036854775808", "--1", " 1"}) {
    EXPECT_FALSE(ParseInteger(bad)) << "`" << bad << "`";
  }
}

}  // namespace
}  // namespace graspd
