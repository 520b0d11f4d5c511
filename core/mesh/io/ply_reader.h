// Stanford PLY: ASCII, binary little-endian and binary big-endian.
#pragma once

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/mesh/io/polygon_soup.h"

namespace graspd {

// The `vertex` element's x, y, z (any numeric type, as doubles: float32 widened exactly, ASCII
// decimals parsed exactly) and the `face` element's `vertex_indices` (or `vertex_index`) lists
// (0-based). Every property type (char uchar short ushort int uint float double and their
// int8 .. float64 names) is read; other elements and properties are read past and ignored.
// The header's counts are checked against the bytes that follow it before anything is
// allocated, and each list length against the bytes left before it is read. ASCII records are
// one per line (blank lines skipped). Errors (InvalidArgument) name the header or data line
// (ASCII) or the byte offset (binary) and what was expected.
absl::StatusOr<PolygonSoup> ReadPly(absl::string_view bytes);

}  // namespace graspd
