// Shared checks of the reader tests.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/mesh/io/polygon_soup.h"
#include "gtest/gtest.h"

namespace graspd::testing {

// The polygons of a soup as index lists, for comparisons.
std::vector<std::vector<int32_t>> Polygons(const PolygonSoup& soup);

// Positions and polygons equal, positions bit for bit (-0 and 0 told apart).
::testing::AssertionResult SameSoup(const PolygonSoup& a, const PolygonSoup& b);

// A structurally sound soup: starts ascending from 0 to corners.size(), indices in range.
::testing::AssertionResult WellFormed(const PolygonSoup& soup);

// Every prefix of `file` (0 .. size - 1 bytes) read with `read`: no crash, and either a
// well-formed soup or InvalidArgument whose message starts with `prefix`. Returns how many
// prefixes were accepted.
template <typename Reader>
int ReadEveryPrefix(const std::string& file, Reader read, const std::string& prefix) {
  int accepted = 0;
  for (size_t n = 0; n < file.size(); ++n) {
    const absl::StatusOr<PolygonSoup> soup = read(absl::string_view(file.data(), n));
    if (soup.ok()) {
      EXPECT_TRUE(WellFormed(*soup)) << "prefix of " << n << " bytes";
      ++accepted;
      continue;
    }
    EXPECT_EQ(soup.status().code(), absl::StatusCode::kInvalidArgument) << n;
    EXPECT_EQ(soup.status().message().substr(0, prefix.size()), prefix)
        << "prefix of " << n << " bytes: " << soup.status();
  }
  return accepted;
}

}  // namespace graspd::testing
