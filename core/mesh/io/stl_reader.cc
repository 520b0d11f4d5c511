#include "core/mesh/io/stl_reader.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/mesh/io/compressed_input.h"
#include "core/mesh/io/decimal_numbers.h"
#include "core/mesh/io/text_lines.h"

namespace graspd {
namespace {

constexpr size_t kHeaderBytes = 80;
constexpr size_t kCountEnd = kHeaderBytes + 4;
constexpr size_t kTriangleBytes = 50;  // normal, 3 vertices (12 float32), 2 attribute bytes

uint32_t TriangleCount(absl::string_view bytes) {
  unsigned char raw[4];
  std::memcpy(raw, bytes.data() + kHeaderBytes, 4);
  return raw[0] | (raw[1] << 8) | (raw[2] << 16) | (static_cast<uint32_t>(raw[3]) << 24);
}

bool SizeMatchesCount(absl::string_view bytes) {
  return bytes.size() >= kCountEnd &&
         bytes.size() - kCountEnd == uint64_t{TriangleCount(bytes)} * kTriangleBytes;
}

float LittleEndianFloat(const char* p) {
  uint32_t bits = 0;
  for (int i = 3; i >= 0; --i) bits = (bits << 8) | static_cast<unsigned char>(p[i]);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

// @pre SizeMatchesCount(bytes)
absl::StatusOr<PolygonSoup> ReadBinary(absl::string_view bytes) {
  const uint32_t count = TriangleCount(bytes);
  PolygonSoup soup;
  soup.vertices.reserve(uint64_t{count} * 3);
  soup.corners.reserve(uint64_t{count} * 3);
  soup.polygon_starts.reserve(uint64_t{count} + 1);
  for (uint32_t t = 0; t < count; ++t) {
    const size_t record = kCountEnd + t * kTriangleBytes;
    for (int v = 0; v < 3; ++v) {
      Vec3 p;
      for (int k = 0; k < 3; ++k) {
        const size_t at = record + 12 + 12 * v + 4 * k;
        p[k] = LittleEndianFloat(bytes.data() + at);
        if (!std::isfinite(p[k])) {
          return absl::InvalidArgumentError(
              absl::StrCat("binary STL byte offset ", at, " (triangle ", t,
                           "): a non-finite coordinate (", p[k], ")"));
        }
      }
      soup.corners.push_back(static_cast<int32_t>(soup.vertices.size()));
      soup.vertices.push_back(p);
    }
    soup.EndPolygon();
  }
  return soup;
}

// Whitespace-separated words over the whole text, with the line of each.
class Words {
 public:
  explicit Words(absl::string_view text) : text_(text) {}

  bool Next(absl::string_view* word) {
    SkipSpace();
    const size_t start = pos_;
    while (pos_ < text_.size() && !absl::ascii_isspace(static_cast<unsigned char>(text_[pos_]))) {
      ++pos_;
    }
    *word = text_.substr(start, pos_ - start);
    return !word->empty();
  }
  // Skips what is left of the current line (a solid's name).
  void SkipLine() {
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
  }
  int64_t line() const { return line_; }

 private:
  void SkipSpace() {
    while (pos_ < text_.size() && absl::ascii_isspace(static_cast<unsigned char>(text_[pos_]))) {
      const char c = text_[pos_++];
      // LF, CRLF and CR each end one line.
      if (c == '\n' || (c == '\r' && (pos_ >= text_.size() || text_[pos_] != '\n'))) ++line_;
    }
  }

  absl::string_view text_;
  size_t pos_ = 0;
  int64_t line_ = 1;
};

class AsciiStl {
 public:
  explicit AsciiStl(absl::string_view text) : words_(text) {}

  absl::StatusOr<PolygonSoup> Read() {
    absl::string_view word;
    if (!words_.Next(&word) || !absl::EqualsIgnoreCase(word, "solid")) {
      return Error("an ASCII STL starts with `solid`");
    }
    while (true) {  // one solid per iteration, `solid` read
      words_.SkipLine();
      RETURN_IF_ERROR(ReadFacets());
      if (!words_.Next(&word)) return std::move(soup_);
      if (!absl::EqualsIgnoreCase(word, "solid")) {
        return Error(
            absl::StrCat("expected `solid` or the end of the file after `endsolid`, "
                         "found `",
                         Printable(word), "`"));
      }
    }
  }

 private:
  absl::Status Error(absl::string_view what) const {
    return absl::InvalidArgumentError(absl::StrCat("ASCII STL line ", words_.line(), ": ", what));
  }

  absl::Status Expect(absl::string_view keyword, absl::string_view context) {
    absl::string_view word;
    if (!words_.Next(&word)) {
      return Error(
          absl::StrCat("the file ends ", context, " (incomplete: expected `", keyword, "`)"));
    }
    if (!absl::EqualsIgnoreCase(word, keyword)) {
      return Error(
          absl::StrCat("expected `", keyword, "` ", context, ", found `", Printable(word), "`"));
    }
    return absl::OkStatus();
  }

  absl::StatusOr<Vec3> Numbers(absl::string_view what, bool finite) {
    Vec3 p;
    for (int k = 0; k < 3; ++k) {
      absl::string_view word;
      const bool read = words_.Next(&word);
      const std::optional<double> x = read ? ParseDecimal(word) : std::nullopt;
      if (!x) {
        return Error(absl::StrCat("a ", what, " that is not three numbers (`", Printable(word),
                                  read ? "`)" : "`: the file ends; incomplete)"));
      }
      if (finite && !std::isfinite(*x)) {
        return Error(absl::StrCat("a non-finite coordinate (`", Printable(word), "`)"));
      }
      p[k] = *x;
    }
    return p;
  }

  // Facets up to and including `endsolid` (whose name, if any, is skipped).
  absl::Status ReadFacets() {
    for (absl::string_view word;;) {
      if (!words_.Next(&word)) {
        return Error("the file ends inside a solid (incomplete: expected `facet` or `endsolid`)");
      }
      if (absl::EqualsIgnoreCase(word, "endsolid")) {
        words_.SkipLine();
        return absl::OkStatus();
      }
      if (!absl::EqualsIgnoreCase(word, "facet")) {
        return Error(absl::StrCat("expected `facet` or `endsolid`, found `", Printable(word), "`"));
      }
      if (!words_.Next(&word) || !absl::EqualsIgnoreCase(word, "normal")) {
        return Error("a facet without `normal` (expected `facet normal nx ny nz`)");
      }
      RETURN_IF_ERROR(Numbers("normal", /*finite=*/false).status());
      RETURN_IF_ERROR(Expect("outer", "after a facet's normal"));
      RETURN_IF_ERROR(Expect("loop", "after `outer`"));
      int vertices = 0;
      while (true) {
        if (!words_.Next(&word)) {
          return Error("the file ends inside a facet (incomplete: expected `vertex` or `endloop`)");
        }
        if (absl::EqualsIgnoreCase(word, "endloop")) break;
        if (!absl::EqualsIgnoreCase(word, "vertex")) {
          return Error(
              absl::StrCat("expected `vertex` or `endloop`, found `", Printable(word), "`"));
        }
        ASSIGN_OR_RETURN(const Vec3 p, Numbers("vertex", /*finite=*/true));
        if (soup_.vertices.size() >= static_cast<size_t>(std::numeric_limits<int32_t>::max())) {
          return Error("more than 2^31 - 1 vertices");
        }
        soup_.corners.push_back(static_cast<int32_t>(soup_.vertices.size()));
        soup_.vertices.push_back(p);
        ++vertices;
      }
      if (vertices < 3) {
        return Error(absl::StrCat("a facet with fewer than 3 vertices (", vertices, ")"));
      }
      soup_.EndPolygon();
      RETURN_IF_ERROR(Expect("endfacet", "after `endloop`"));
    }
  }

  Words words_;
  PolygonSoup soup_;
};

// Control bytes no text has, which float32 data almost always contains.
bool HasBinaryBytes(absl::string_view bytes) {
  for (char c : bytes) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x09 || (u >= 0x0e && u < 0x20) || u == 0x7f) return true;
  }
  return false;
}

bool StartsWithSolid(absl::string_view bytes) {
  if (absl::StartsWith(bytes, "\xEF\xBB\xBF")) bytes.remove_prefix(3);
  return absl::StartsWithIgnoreCase(absl::StripLeadingAsciiWhitespace(bytes), "solid");
}

}  // namespace

absl::StatusOr<PolygonSoup> ReadStl(absl::string_view bytes) {
  // A binary header is 80 arbitrary bytes, so the size decides first (even over gzip's magic).
  if (SizeMatchesCount(bytes)) return ReadBinary(bytes);
  RETURN_IF_ERROR(RejectCompressed(bytes, "STL"));
  if (StartsWithSolid(bytes)) {
    const absl::string_view text =
        absl::StartsWith(bytes, "\xEF\xBB\xBF") ? bytes.substr(3) : bytes;
    absl::StatusOr<PolygonSoup> soup = AsciiStl(text).Read();
    if (soup.ok() || bytes.size() < kCountEnd || !HasBinaryBytes(bytes)) return soup;
    // Binary headers may start with `solid` too: say why the file was read as text.
    return absl::InvalidArgumentError(absl::StrCat(
        soup.status().message(), " (read as ASCII STL: the file starts with `solid` and is not ",
        "84 + 50 x ", TriangleCount(bytes), " bytes, the size the triangle count at byte 80 of a ",
        "binary STL gives)"));
  }
  if (bytes.size() < kCountEnd) {
    return absl::InvalidArgumentError(absl::StrCat(
        "binary STL byte offset 0: the file has ", bytes.size(),
        " bytes, fewer than the 84 of a binary STL's header and triangle count (an ASCII STL "
        "starts with `solid`)"));
  }
  const uint32_t count = TriangleCount(bytes);
  return absl::InvalidArgumentError(absl::StrCat(
      "binary STL byte offset 80: the triangle count ", count, " needs 84 + 50 x ", count, " = ",
      kCountEnd + uint64_t{count} * kTriangleBytes, " bytes, but the file has ", bytes.size(),
      "; it is truncated or its count is wrong"));
}

}  // namespace graspd
