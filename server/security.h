// graspd's transport security helpers: bearer-token checking for every GraspPlanner call and
// the start-up checks of the TLS files (server/main.cc: --auth_token_file, --tls_cert_file,
// --tls_key_file, --tls_client_ca_file).
//
//   absl::StatusOr<std::vector<std::string>> tokens = ParseTokenFile(text);
//   BearerTokenAuth auth(*tokens);
//   absl::Status status = auth.Check(authorization_metadata);  // UNAUTHENTICATED or OK
//
// Tokens are kept only as SHA-256 digests and compared in constant time (CRYPTO_memcmp over
// equal-length digests, every configured token compared, no early exit), so neither a token's
// bytes nor its length leak through timing. Nothing here logs or returns a token.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace graspd::server {

// The metadata key clients send the token in: "authorization: Bearer <token>".
inline constexpr char kAuthorizationKey[] = "authorization";

// The tokens of a token file: one per line; surrounding whitespace (and a CR) is trimmed,
// empty lines and lines starting with '#' are skipped. InvalidArgument if it holds none or a
// token has inner whitespace or non-printable characters (the message never quotes a token).
absl::StatusOr<std::vector<std::string>> ParseTokenFile(absl::string_view text);

class BearerTokenAuth {
 public:
  // `tokens` must not be empty.
  explicit BearerTokenAuth(const std::vector<std::string>& tokens);

  // OK iff `authorization` (the call's authorization metadata, nullopt when absent) is
  // "Bearer <token>" (scheme case-insensitive) with one of the configured tokens; else
  // UNAUTHENTICATED saying what to send.
  absl::Status Check(std::optional<absl::string_view> authorization) const;

  size_t size() const { return digests_.size(); }

 private:
  std::vector<std::array<unsigned char, 32>> digests_;
};

// The whole of a file (for the token and PEM files), or FailedPrecondition naming the file
// and the reason. `what` says which flag it is for ("--tls_cert_file").
absl::StatusOr<std::string> ReadSecretFile(absl::string_view what, const std::string& path);

// InvalidArgument unless `pem` holds at least one X.509 certificate (PEM).
absl::Status CheckCertificatesPem(absl::string_view what, const std::string& pem);
// InvalidArgument unless `key_pem` is a PEM private key that belongs to the first certificate
// of `cert_pem`.
absl::Status CheckKeyMatchesCertificate(const std::string& cert_pem, const std::string& key_pem);

}  // namespace graspd::server
