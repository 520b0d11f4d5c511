// Content addressing for uploads: a mesh's id is the SHA-256 of its bytes.
//
//   const std::string mesh_id = Sha256Hex(upload_bytes);  // 64 lowercase hex digits
//
//   Sha256Hasher hasher;  // the same digest, of bytes that arrive in pieces
//   for (absl::string_view chunk : chunks) hasher.Update(chunk);
//   const std::string same_id = std::move(hasher).HexDigest();
#pragma once

#include <memory>
#include <string>

#include "absl/strings/string_view.h"

struct evp_md_ctx_st;  // OpenSSL's EVP_MD_CTX

namespace graspd {

// The SHA-256 digest of `bytes` as 64 lowercase hexadecimal digits. Thread-safe.
// Aborts only if OpenSSL cannot compute a digest at all (an installation fault).
std::string Sha256Hex(absl::string_view bytes);

// Sha256Hex of the concatenation of every Update's bytes, computed as they come (an upload
// hashes each chunk on arrival instead of the whole file afterwards). One object per thread at
// a time; aborts like Sha256Hex.
class Sha256Hasher {
 public:
  Sha256Hasher();
  ~Sha256Hasher();
  Sha256Hasher(const Sha256Hasher&) = delete;
  Sha256Hasher& operator=(const Sha256Hasher&) = delete;

  void Update(absl::string_view bytes);
  // The digest of everything given so far; the hasher is spent (Update or HexDigest again
  // abort).
  std::string HexDigest() &&;

 private:
  struct Free {
    void operator()(evp_md_ctx_st* context) const;
  };
  std::unique_ptr<evp_md_ctx_st, Free> context_;
};

}  // namespace graspd
