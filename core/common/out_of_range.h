// The one wording of a parameter outside its range, for every rule in core (solver, objective,
// friction, budget): "<name> = <value> is out of range: it must be <allowed>."
#pragma once

#include <cstdint>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace graspd {

// InvalidArgument naming the parameter, the value given and what is allowed (e.g. "an integer
// from 2 to 8"). Integers are printed whole, reals as absl::StrCat prints doubles.
inline absl::Status OutOfRangeError(absl::string_view name, double value,
                                    absl::string_view allowed) {
  return absl::InvalidArgumentError(
      absl::StrCat(name, " = ", value, " is out of range: it must be ", allowed, "."));
}
inline absl::Status OutOfRangeError(absl::string_view name, int64_t value,
                                    absl::string_view allowed) {
  return absl::InvalidArgumentError(
      absl::StrCat(name, " = ", value, " is out of range: it must be ", allowed, "."));
}
inline absl::Status OutOfRangeError(absl::string_view name, int value, absl::string_view allowed) {
  return OutOfRangeError(name, static_cast<int64_t>(value), allowed);
}

}  // namespace graspd
