#include "core/search/solver_reports.h"

namespace graspd {

absl::string_view InitMethodName(InitMethod method) {
  switch (method) {
    case InitMethod::kRandom:
      return "random";
    case InitMethod::kKMeans:
      return "kmeans";
    case InitMethod::kGiven:
      return "given";
    case InitMethod::kCoarseBest:
      return "coarse";
    case InitMethod::kPolish:
      return "polish";
  }
  return "unknown";
}

}  // namespace graspd
