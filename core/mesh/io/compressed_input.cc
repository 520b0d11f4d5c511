#include "core/mesh/io/compressed_input.h"

#include "absl/strings/str_cat.h"

namespace graspd {

absl::Status RejectCompressed(absl::string_view bytes, absl::string_view format) {
  if (bytes.substr(0, 2) == "\x1f\x8b") {
    return absl::InvalidArgumentError(
        absl::StrCat(format, " byte offset 0: the bytes are gzip-compressed data, not a ", format,
                     " file; compressed data: decompress it first"));
  }
  return absl::OkStatus();
}

}  // namespace graspd
