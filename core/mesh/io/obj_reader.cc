#include "core/mesh/io/obj_reader.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/mesh/io/compressed_input.h"
#include "core/mesh/io/decimal_numbers.h"
#include "core/mesh/io/text_lines.h"

namespace graspd {
namespace {

absl::Status LineError(int64_t line, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("OBJ line ", line, ": ", what));
}

absl::Status ReadVertex(LineTokens& tokens, int64_t line, PolygonSoup& soup) {
  if (soup.vertices.size() >= static_cast<size_t>(std::numeric_limits<int32_t>::max())) {
    return LineError(line, "more than 2^31 - 1 vertices");
  }
  Vec3 p;
  for (int k = 0; k < 3; ++k) {
    absl::string_view token;
    if (!tokens.Next(&token)) {
      return LineError(line, absl::StrCat("a `v` statement needs 3 coordinates, found ", k));
    }
    const std::optional<double> x = ParseDecimal(token);
    if (!x) {
      return LineError(line, absl::StrCat("vertex coordinate `", Printable(token),
                                          "` is not a decimal number within the doubles (past "
                                          "+-1.8e308 it would be non-finite); every coordinate "
                                          "must be a finite decimal number"));
    }
    if (!std::isfinite(*x)) {
      return LineError(line, absl::StrCat("vertex coordinate `", Printable(token),
                                          "` is non-finite; every coordinate must be finite"));
    }
    p[k] = *x;
  }
  // Optional w or vertex colours: numbers, not used.
  for (absl::string_view token; tokens.Next(&token);) {
    if (!ParseDecimal(token)) {
      return LineError(line, absl::StrCat("`", Printable(token),
                                          "` after the coordinates of a `v` "
                                          "statement is not a number"));
    }
  }
  soup.vertices.push_back(p);
  return absl::OkStatus();
}

// The vertex part of one face corner (`i`, `i/t`, `i//n`, `i/t/n`), as a 0-based index.
absl::StatusOr<int32_t> CornerIndex(absl::string_view corner, int64_t line, int64_t vertices) {
  const size_t slash = corner.find('/');
  const absl::string_view index_text = corner.substr(0, slash);
  if (slash != absl::string_view::npos) {
    const absl::string_view rest = corner.substr(slash + 1);
    const size_t second = rest.find('/');
    const absl::string_view t = rest.substr(0, second);
    const absl::string_view n =
        second == absl::string_view::npos ? absl::string_view() : rest.substr(second + 1);
    const bool valid = (t.empty() || ParseInteger(t)) &&
                       (second == absl::string_view::npos || ParseInteger(n)) &&
                       !(t.empty() && second == absl::string_view::npos);
    if (!valid) {
      return LineError(line, absl::StrCat("face corner `", Printable(corner),
                                          "` is not i, i/t, i//n or i/t/n with integers"));
    }
  }
  const std::optional<int64_t> i = ParseInteger(index_text);
  if (!i) {
    return LineError(line, absl::StrCat("face corner `", Printable(corner),
                                        "` does not start with an integer vertex index"));
  }
  const int64_t index = *i > 0 ? *i - 1 : vertices + *i;
  if (*i == 0 || index < 0 || index >= vertices) {
    return LineError(line, absl::StrCat("face index ", *i, " is out of range (1-based indices, ",
                                        vertices, " vertices so far)"));
  }
  return static_cast<int32_t>(index);
}

absl::Status ReadFace(LineTokens& tokens, int64_t line, PolygonSoup& soup) {
  const int64_t vertices = static_cast<int64_t>(soup.vertices.size());
  int64_t count = 0;
  for (absl::string_view token; tokens.Next(&token); ++count) {
    ASSIGN_OR_RETURN(const int32_t index, CornerIndex(token, line, vertices));
    soup.corners.push_back(index);
  }
  if (count < 3) {
    return LineError(line, absl::StrCat("a face of ", count,
                                        " vertex indices has no triangles; "
                                        "an `f` statement needs at least 3"));
  }
  soup.EndPolygon();
  return absl::OkStatus();
}

absl::Status ReadStatement(absl::string_view statement, int64_t line, PolygonSoup& soup) {
  LineTokens tokens(WithoutComment(statement));
  absl::string_view keyword;
  if (!tokens.Next(&keyword)) return absl::OkStatus();
  if (keyword == "v") return ReadVertex(tokens, line, soup);
  if (keyword == "f") return ReadFace(tokens, line, soup);
  return absl::OkStatus();  // not geometry a grasp needs
}

}  // namespace

absl::StatusOr<PolygonSoup> ReadObj(absl::string_view bytes) {
  RETURN_IF_ERROR(RejectCompressed(bytes, "OBJ"));
  PolygonSoup soup;
  TextLines lines(bytes);
  std::string continued;  // a statement continued over lines ending in a backslash
  int64_t first_line = 0;
  for (absl::string_view line; lines.Next(&line);) {
    if (continued.empty()) first_line = lines.line_number();
    if (!line.empty() && line.back() == '\\') {
      continued.append(line.data(), line.size() - 1);
      continued.push_back(' ');
      if (!lines.rest().empty()) continue;
      line = {};
    }
    if (!continued.empty()) {
      continued.append(line.data(), line.size());
      line = continued;
    }
    RETURN_IF_ERROR(ReadStatement(line, first_line, soup));
    continued.clear();
  }
  return soup;
}

}  // namespace graspd
