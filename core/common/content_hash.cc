#include "core/common/content_hash.h"

#include <openssl/evp.h>

#include <cstdio>
#include <cstdlib>

namespace graspd {
namespace {

[[noreturn]] void Abort(const char* what) {
  std::fprintf(stderr, "graspd: OpenSSL %s(SHA-256) failed\n", what);
  std::abort();
}

std::string Hex(const unsigned char* digest, unsigned int digest_size) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex(2 * digest_size, '0');
  for (unsigned int i = 0; i < digest_size; ++i) {
    hex[2 * i] = kHex[digest[i] >> 4];
    hex[2 * i + 1] = kHex[digest[i] & 0xf];
  }
  return hex;
}

}  // namespace

std::string Sha256Hex(absl::string_view bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int digest_size = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &digest_size, EVP_sha256(), nullptr) != 1) {
    Abort("EVP_Digest");
  }
  return Hex(digest, digest_size);
}

void Sha256Hasher::Free::operator()(evp_md_ctx_st* context) const { EVP_MD_CTX_free(context); }

Sha256Hasher::Sha256Hasher() : context_(EVP_MD_CTX_new()) {
  if (context_ == nullptr || EVP_DigestInit_ex(context_.get(), EVP_sha256(), nullptr) != 1) {
    Abort("EVP_DigestInit_ex");
  }
}

Sha256Hasher::~Sha256Hasher() = default;

void Sha256Hasher::Update(absl::string_view bytes) {
  if (context_ == nullptr || EVP_DigestUpdate(context_.get(), bytes.data(), bytes.size()) != 1) {
    Abort("EVP_DigestUpdate");
  }
}

std::string Sha256Hasher::HexDigest() && {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int digest_size = 0;
  if (context_ == nullptr || EVP_DigestFinal_ex(context_.get(), digest, &digest_size) != 1) {
    Abort("EVP_DigestFinal_ex");
  }
  context_.reset();
  return Hex(digest, digest_size);
}

}  // namespace graspd
