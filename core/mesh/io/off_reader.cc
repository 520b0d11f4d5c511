#include "core/mesh/io/off_reader.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "core/common/status_macros.h"
#include "core/mesh/io/compressed_input.h"
#include "core/mesh/io/decimal_numbers.h"
#include "core/mesh/io/text_lines.h"

namespace graspd {
namespace {

// The least bytes a vertex line ("0 0 0") and a face line take with their line ends (but the
// last): a bound on the declared counts. The face bound is loose so that a face too short
// ("2 0 1") is reported as such rather than as wrong counts.
constexpr int64_t kMinVertexBytes = 6;
constexpr int64_t kMinFaceBytes = 2;

class OffReader {
 public:
  explicit OffReader(absl::string_view bytes) : lines_(bytes) {}

  absl::StatusOr<PolygonSoup> Read() {
    LineTokens tokens = LineTokens(absl::string_view());
    if (!NextContentLine(&tokens)) {
      return absl::InvalidArgumentError("OFF line 1: the file has no header or counts");
    }
    RETURN_IF_ERROR(ReadKeyword(tokens));
    if (tokens.AtEnd() && !NextContentLine(&tokens)) {
      return Error("the file ends before the counts line `vertices faces edges`");
    }
    RETURN_IF_ERROR(ReadCounts(tokens));
    for (int64_t v = 0; v < vertices_; ++v) RETURN_IF_ERROR(ReadVertex(v));
    for (int64_t f = 0; f < faces_; ++f) RETURN_IF_ERROR(ReadFace(f));
    if (NextContentLine(&tokens)) {
      return Error(absl::StrCat("`", Printable(tokens.Rest()), "` after the ", faces_,
                                " faces the counts declare; the counts are wrong"));
    }
    return std::move(soup_);
  }

 private:
  absl::Status Error(absl::string_view what) const {
    return absl::InvalidArgumentError(absl::StrCat("OFF line ", lines_.line_number(), ": ", what));
  }

  // The next line with something besides a comment.
  bool NextContentLine(LineTokens* tokens) {
    for (absl::string_view line; lines_.Next(&line);) {
      *tokens = LineTokens(WithoutComment(line));
      if (!tokens->AtEnd()) return true;
    }
    return false;
  }

  // The header keyword, if the first line has one (it is optional).
  absl::Status ReadKeyword(LineTokens& tokens) {
    const absl::string_view rest = tokens.Rest();
    const absl::string_view first = rest.substr(0, rest.find_first_of(" \t\v\f"));
    if (ParseInteger(first)) return absl::OkStatus();  // no keyword: the counts
    absl::string_view keyword;
    tokens.Next(&keyword);
    // In any case, as format detection takes it (mesh_loader.cc): "off" is still OFF.
    const std::string upper = absl::AsciiStrToUpper(keyword);
    if (!absl::EndsWith(upper, "OFF")) {
      return Error(
          absl::StrCat("expected the header `OFF` (or COFF, NOFF, STOFF, ...) or the "
                       "counts, found `",
                       Printable(keyword), "`"));
    }
    absl::string_view prefix = absl::string_view(upper).substr(0, upper.size() - 3);
    absl::ConsumePrefix(&prefix, "ST");
    absl::ConsumePrefix(&prefix, "C");
    absl::ConsumePrefix(&prefix, "N");
    if (!prefix.empty()) {
      return Error(absl::StrCat("the OFF variant `", Printable(keyword),
                                "` is not supported (only 3-D: OFF, COFF, NOFF, CNOFF, STOFF, "
                                "...)"));
    }
    if (!tokens.AtEnd() && tokens.Rest().substr(0, 6) == "BINARY") {
      return Error("binary OFF is not supported; write it as ASCII OFF");
    }
    return absl::OkStatus();
  }

  absl::Status ReadCounts(LineTokens& tokens) {
    int64_t counts[3] = {0, 0, 0};
    int found = 0;
    for (absl::string_view token; found < 3 && tokens.Next(&token); ++found) {
      const std::optional<int64_t> count = ParseInteger(token);
      if (!count || *count < 0) {
        return Error(absl::StrCat("the count `", Printable(token),
                                  "` is not a non-negative integer (expected `vertices faces "
                                  "edges`)"));
      }
      counts[found] = *count;
    }
    if (found < 2 || !tokens.AtEnd()) {
      return Error("expected the counts `vertices faces edges` (edges optional)");
    }
    vertices_ = counts[0];
    faces_ = counts[1];
    if (vertices_ > std::numeric_limits<int32_t>::max()) {
      return Error(absl::StrCat(vertices_, " vertices, more than 2^31 - 1"));
    }
    const long double needed = static_cast<long double>(vertices_) * kMinVertexBytes +
                               static_cast<long double>(faces_) * kMinFaceBytes - 1;
    const size_t available = lines_.rest().size();
    if (needed > static_cast<long double>(available)) {
      return Error(absl::StrCat(vertices_, " vertices and ", faces_, " faces need at least ",
                                static_cast<double>(needed), " bytes, but only ", available,
                                " follow; the counts are wrong or the file is truncated"));
    }
    soup_.vertices.reserve(static_cast<size_t>(vertices_));
    soup_.polygon_starts.reserve(static_cast<size_t>(faces_) + 1);
    return absl::OkStatus();
  }

  absl::Status ReadVertex(int64_t v) {
    LineTokens tokens = LineTokens(absl::string_view());
    if (!NextContentLine(&tokens)) {
      return Error(absl::StrCat("the file ends before vertex ", v, " of ", vertices_,
                                " (truncated, or the counts are wrong)"));
    }
    Vec3 p;
    for (int k = 0; k < 3; ++k) {
      absl::string_view token;
      const bool read = tokens.Next(&token);
      const std::optional<double> x = read ? ParseDecimal(token) : std::nullopt;
      if (!x) {
        return Error(absl::StrCat("vertex ", v, ": `", Printable(token),
                                  "` is not a number (expected x y z)"));
      }
      if (!std::isfinite(*x)) {
        return Error(
            absl::StrCat("vertex ", v, ": a non-finite coordinate (`", Printable(token), "`)"));
      }
      p[k] = *x;
    }
    RETURN_IF_ERROR(OnlyNumbersLeft(tokens, absl::StrCat("vertex ", v)));
    soup_.vertices.push_back(p);
    return absl::OkStatus();
  }

  absl::Status ReadFace(int64_t f) {
    LineTokens tokens = LineTokens(absl::string_view());
    if (!NextContentLine(&tokens)) {
      return Error(absl::StrCat("the file ends before face ", f, " of ", faces_,
                                " (truncated, or the counts are wrong)"));
    }
    absl::string_view token;
    tokens.Next(&token);
    const std::optional<int64_t> n = ParseInteger(token);
    if (!n) {
      return Error(absl::StrCat("face ", f, ": `", Printable(token),
                                "` is not a number (expected `n i1 .. in`)"));
    }
    if (*n < 3) {
      return Error(absl::StrCat("face ", f, " has ", *n,
                                " vertices; a face needs at least 3 (expected `n i1 .. in`)"));
    }
    for (int64_t k = 0; k < *n; ++k) {
      if (!tokens.Next(&token)) {
        return Error(
            absl::StrCat("face ", f, " has ", k, " of the ", *n, " vertex indices it declares"));
      }
      const std::optional<int64_t> index = ParseInteger(token);
      if (!index) {
        return Error(absl::StrCat("face ", f, ": the vertex index `", Printable(token),
                                  "` is not a number"));
      }
      if (*index < 0 || *index >= vertices_) {
        return Error(absl::StrCat("face ", f, " refers to vertex ", *index, ", but there are ",
                                  vertices_, " vertices (0-based indices)"));
      }
      soup_.corners.push_back(static_cast<int32_t>(*index));
    }
    RETURN_IF_ERROR(OnlyNumbersLeft(tokens, absl::StrCat("face ", f)));
    soup_.EndPolygon();
    return absl::OkStatus();
  }

  // Colours, normals or texture coordinates after the geometry: numbers, ignored.
  absl::Status OnlyNumbersLeft(LineTokens& tokens, absl::string_view what) {
    for (absl::string_view token; tokens.Next(&token);) {
      if (!ParseDecimal(token)) {
        return Error(
            absl::StrCat(what, ": `", Printable(token), "` after its values is not a number"));
      }
    }
    return absl::OkStatus();
  }

  TextLines lines_;
  int64_t vertices_ = 0;
  int64_t faces_ = 0;
  PolygonSoup soup_;
};

}  // namespace

absl::StatusOr<PolygonSoup> ReadOff(absl::string_view bytes) {
  RETURN_IF_ERROR(RejectCompressed(bytes, "OFF"));
  return OffReader(bytes).Read();
}

}  // namespace graspd
