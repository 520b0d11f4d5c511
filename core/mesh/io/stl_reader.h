// STL, binary and ASCII.
#pragma once

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/mesh/io/polygon_soup.h"

namespace graspd {

// Three vertices per triangle, in file order (STL repeats shared corners: joining them is the
// business of soup_to_mesh.h); normals and attribute bytes are ignored. A file whose size is
// exactly 84 + 50 * (the triangle count at byte 80) is binary, whatever its header says;
// otherwise a file starting with `solid` is ASCII (`solid` .. `facet normal` .. `outer loop`
// .. `vertex x y z` (3 or more) .. `endloop` .. `endfacet` .. `endsolid`, keywords in any case,
// several solids allowed), and anything else is a binary STL whose size does not match its
// count, which is reported without allocating. Errors (InvalidArgument) name the line (ASCII)
// or the byte offset (binary) and what was expected.
absl::StatusOr<PolygonSoup> ReadStl(absl::string_view bytes);

}  // namespace graspd
