// Wavefront OBJ, the convention of tests/data/README.md: only `v` and `f` statements count.
#pragma once

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/mesh/io/polygon_soup.h"

namespace graspd {

// One `v` record per vertex (x y z, then optional numbers such as w or a colour, ignored) and
// one polygon per `f` statement, whose corners are `i`, `i/t`, `i//n` or `i/t/n`: only `i`
// counts, 1-based, a negative `i` counting back from the vertices read so far. Every other
// statement (vt, vn, o, g, s, usemtl, mtllib, l, p, ...) is ignored, as are `#` comments. Lines
// end at LF, CRLF or CR; a trailing backslash continues a statement; a UTF-8 byte-order mark is
// skipped. Errors (InvalidArgument) name the line and what was expected.
absl::StatusOr<PolygonSoup> ReadObj(absl::string_view bytes);

}  // namespace graspd
