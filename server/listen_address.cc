#include "server/listen_address.h"

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace graspd::server {

absl::Status ValidateListenAddress(absl::string_view flag, absl::string_view address) {
  if (absl::StartsWith(address, "unix:") || absl::StartsWith(address, "unix-abstract:")) {
    return absl::OkStatus();
  }
  const auto bad = [&](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat("--", flag, " = \"", address, "\" ", why,
                                                   ": give HOST:PORT, e.g. 127.0.0.1:50051, "
                                                   "[::1]:50051 or 0.0.0.0:0 (any free port)"));
  };
  const size_t colon = address.rfind(':');
  if (colon == absl::string_view::npos) return bad("has no port");
  const absl::string_view host = address.substr(0, colon);
  const absl::string_view port = address.substr(colon + 1);
  if (host.empty()) return bad("has no host");
  // An IPv6 host must be bracketed, or "::1:50051" would be ambiguous.
  if (absl::StrContains(host, ':') && !(host.front() == '[' && host.back() == ']')) {
    return bad("has an IPv6 host without brackets");
  }
  int value = -1;
  if (port.empty() || port.find_first_not_of("0123456789") != absl::string_view::npos ||
      port.size() > 5 || !absl::SimpleAtoi(port, &value) || value > 65535) {
    return bad("has a port that is not an integer from 0 to 65535");
  }
  return absl::OkStatus();
}

}  // namespace graspd::server
