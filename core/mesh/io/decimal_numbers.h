// Numbers of the text formats (OBJ, ASCII PLY and STL, OFF), parsed exactly.
#pragma once

#include <cstdint>
#include <optional>

#include "absl/strings/string_view.h"

namespace graspd {

// The double nearest to the decimal `token` (std::from_chars rounds correctly, so 17
// significant digits give back the written double bit for bit). The whole token must be the
// number; a leading '+' is accepted; "inf" and "nan" parse (callers decide about them). nullopt
// for anything else, and for magnitudes outside the doubles (1e400, 1e-400).
std::optional<double> ParseDecimal(absl::string_view token);

// A decimal integer (optional sign, digits only); nullopt if it is not one or overflows int64.
std::optional<int64_t> ParseInteger(absl::string_view token);

}  // namespace graspd
