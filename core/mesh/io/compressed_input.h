// Compressed uploads: gzip is recognised by its magic bytes and decompressed (zlib), with a limit
// on the decompressed size so that a small upload cannot make the server hold gigabytes (a zip
// bomb). The readers themselves take plain files only and say so for gzip data.
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace graspd {

// Whether `bytes` start with the gzip magic (1f 8b).
bool IsGzip(absl::string_view bytes);

// InvalidArgument if `bytes` are gzip data; `format` names the reader.
absl::Status RejectCompressed(absl::string_view bytes, absl::string_view format);

// The bytes of a gzip file (several members concatenated are one file, as gunzip reads them).
// InvalidArgument for corrupt or truncated data (naming the compressed byte offset),
// ResourceExhausted once the output would pass `max_bytes`, before anything is allocated for it.
absl::StatusOr<std::string> Gunzip(absl::string_view bytes, int64_t max_bytes);

}  // namespace graspd
