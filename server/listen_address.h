// Checks a listening address flag before gRPC sees it: gRPC takes "host:99999" and listens on
// the port modulo 65536 (99999 -> 34463), which is never what the operator meant.
#pragma once

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace graspd::server {

// OK for "HOST:PORT" (HOST a name, an IPv4 address or a bracketed IPv6 address such as
// "[::1]") with PORT a decimal from 0 (any free port) to 65535, and for "unix:PATH" /
// "unix-abstract:NAME"; else InvalidArgument naming `flag` and what to give.
absl::Status ValidateListenAddress(absl::string_view flag, absl::string_view address);

}  // namespace graspd::server
