// Object File Format (OFF), ASCII.
#pragma once

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/mesh/io/polygon_soup.h"

namespace graspd {

// An optional header keyword (OFF, COFF, NOFF, CNOFF, STOFF, ...: the 3-D variants), the counts
// `vertices faces [edges]` (on the header's line or the next), then one vertex per line (x y z,
// then optional numbers such as a colour or normal) and one face per line (`n i1 .. in`,
// 0-based, then optional colour numbers). `#` comments and blank lines are skipped; lines end
// at LF, CRLF or CR; a UTF-8 byte-order mark is skipped. The counts are checked against the
// file's size before anything is allocated; binary OFF and 4-D / n-D variants are refused.
// Errors (InvalidArgument) name the line and what was expected.
absl::StatusOr<PolygonSoup> ReadOff(absl::string_view bytes);

}  // namespace graspd
