// Content addressing for uploads: a mesh's id is the SHA-256 of its bytes.
//
//   const std::string mesh_id = Sha256Hex(upload_bytes);  // 64 lowercase hex digits
#pragma once

#include <string>

#include "absl/strings/string_view.h"

namespace graspd {

// The SHA-256 digest of `bytes` as 64 lowercase hexadecimal digits. Thread-safe.
// Aborts only if OpenSSL cannot compute a digest at all (an installation fault).
std::string Sha256Hex(absl::string_view bytes);

}  // namespace graspd
