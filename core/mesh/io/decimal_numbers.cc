#include "core/mesh/io/decimal_numbers.h"

#include <charconv>
#include <system_error>

namespace graspd {
namespace {

// std::from_chars takes no '+', but files write one ("v +1.0 ...").
absl::string_view WithoutPlus(absl::string_view token) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-' && token[1] != '+') {
    token.remove_prefix(1);
  }
  return token;
}

}  // namespace

std::optional<double> ParseDecimal(absl::string_view token) {
  token = WithoutPlus(token);
  if (token.empty()) return std::nullopt;
  double value = 0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

std::optional<int64_t> ParseInteger(absl::string_view token) {
  token = WithoutPlus(token);
  if (token.empty()) return std::nullopt;
  int64_t value = 0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

}  // namespace graspd
