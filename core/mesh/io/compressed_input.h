// Compressed uploads are recognised by their magic bytes, so that a gzipped mesh gets a message
// that says so instead of a parse error about its first "line".
#pragma once

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace graspd {

// InvalidArgument if `bytes` start with the gzip magic (1f 8b); `format` names the reader.
absl::Status RejectCompressed(absl::string_view bytes, absl::string_view format);

}  // namespace graspd
