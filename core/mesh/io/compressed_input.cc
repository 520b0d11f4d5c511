#include "core/mesh/io/compressed_input.h"

#include <zlib.h>

#include <algorithm>
#include <limits>

#include "absl/strings/str_cat.h"

namespace graspd {

bool IsGzip(absl::string_view bytes) { return bytes.substr(0, 2) == "\x1f\x8b"; }

absl::Status RejectCompressed(absl::string_view bytes, absl::string_view format) {
  if (IsGzip(bytes)) {
    return absl::InvalidArgumentError(
        absl::StrCat(format, " byte offset 0: the bytes are gzip-compressed data, not a ", format,
                     " file; compressed data: decompress it first"));
  }
  return absl::OkStatus();
}

namespace {

// Inflates `bytes` and appends the output to *out, or only counts it when out is null; *size is
// the decompressed size so far. Stops with ResourceExhausted once it would pass max_bytes.
absl::Status Inflate(absl::string_view bytes, int64_t max_bytes, std::string* out, int64_t* size) {
  z_stream z{};
  // 15 + 16: a gzip header and trailer (not zlib's, not raw deflate).
  if (inflateInit2(&z, 15 + 16) != Z_OK) {
    return absl::InternalError("zlib could not start decompressing");
  }
  char buffer[1 << 16];
  size_t in_pos = 0;
  const auto corrupt = [&](absl::string_view what) {
    return absl::InvalidArgumentError(
        absl::StrCat("gzip byte offset ", in_pos - z.avail_in, ": ", what,
                     "; upload the whole .gz file, or the file uncompressed"));
  };
  absl::Status status;
  while (status.ok()) {
    if (z.avail_in == 0 && in_pos < bytes.size()) {
      const size_t chunk =
          std::min<size_t>(bytes.size() - in_pos, std::numeric_limits<uInt>::max());
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + in_pos));
      z.avail_in = static_cast<uInt>(chunk);
      in_pos += chunk;
    }
    z.next_out = reinterpret_cast<Bytef*>(buffer);
    z.avail_out = sizeof(buffer);
    const int rc = inflate(&z, Z_NO_FLUSH);
    const size_t produced = sizeof(buffer) - z.avail_out;
    if (*size + static_cast<int64_t>(produced) > max_bytes) {
      status = absl::ResourceExhaustedError(
          absl::StrCat("the gzip data decompresses to more than the limit of ", max_bytes,
                       " bytes; upload a smaller mesh (or simplify it)"));
      break;
    }
    *size += static_cast<int64_t>(produced);
    if (out != nullptr) out->append(buffer, produced);
    if (rc == Z_STREAM_END) {
      // Another member may follow (cat a.gz b.gz); anything else after the end is an error.
      const size_t rest = z.avail_in + (bytes.size() - in_pos);
      if (rest == 0) break;
      if (!IsGzip(bytes.substr(bytes.size() - rest))) {
        status = corrupt("data after the end of the gzip stream");
        break;
      }
      inflateReset(&z);
      continue;
    }
    if (rc == Z_BUF_ERROR && z.avail_in == 0 && in_pos == bytes.size()) {
      status = corrupt("the data ends inside the gzip stream (truncated)");
    } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
      status = corrupt(absl::StrCat(
          "the data is not valid gzip (zlib: ", z.msg != nullptr ? z.msg : "error", ")"));
    }
  }
  inflateEnd(&z);
  return status;
}

}  // namespace

absl::StatusOr<std::string> Gunzip(absl::string_view bytes, int64_t max_bytes) {
  // Twice: first only counting, so that a zip bomb is refused without allocating, and the
  // output is then allocated once at its size (a string grown by doubling to hundreds of MB
  // leaves the allocator's arenas holding memory after it is freed).
  int64_t size = 0;
  absl::Status counted = Inflate(bytes, max_bytes, nullptr, &size);
  if (!counted.ok()) return counted;
  std::string out;
  out.reserve(static_cast<size_t>(size));
  int64_t written = 0;
  absl::Status inflated = Inflate(bytes, max_bytes, &out, &written);
  if (!inflated.ok()) return inflated;
  return out;
}

}  // namespace graspd
