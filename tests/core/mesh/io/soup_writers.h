// Writers of polygon soups in the four formats, for round trips through the readers. Text
// formats write 17 significant digits, which every double survives.
#pragma once

#include <cstring>
#include <string>
#include <utility>

#include "core/mesh/io/polygon_soup.h"

namespace graspd::testing {

std::string WriteObjText(const PolygonSoup& soup);
std::string WriteOffText(const PolygonSoup& soup);
// Triangles only (the soup's polygons must all have 3 corners).
std::string WriteAsciiStl(const PolygonSoup& soup);
// float32 coordinates: exact only for positions that are floats.
std::string WriteBinaryStl(const PolygonSoup& soup);

enum class PlyEncoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
// Coordinates as `double` (or `float` if float_coordinates), faces as `list uchar int`.
std::string WritePly(const PolygonSoup& soup, PlyEncoding encoding, bool float_coordinates = false);

// Appends `value` as its bytes in the given byte order.
template <typename T>
void AppendBinary(std::string& out, T value, bool big_endian) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big_endian) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
  }
  out.append(raw, sizeof(T));
}

// x rounded to the nearest float, through a volatile: g++ 12.2's SLP vectoriser (-O2, -O3)
// miscompiles `for (Vec3& p : v) for (k..3) p[k] = static_cast<float>(p[k]);`, leaving some
// coordinates unrounded (fine with -fno-tree-slp-vectorize, and with clang).
inline double RoundedToFloat(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

// A small closed soup (an octahedron of 8 triangles) with coordinates of 17 significant digits.
PolygonSoup OctahedronSoup();

}  // namespace graspd::testing
