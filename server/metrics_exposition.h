// The server's statistics (GetServerStatsResponse, as GraspPlanner.GetServerStats reports
// them) in the Prometheus text exposition format, version 0.0.4, for graspd's /metrics. A pure
// function: no transport, no clock; the same message gives the same text.
//
//   v1::GetServerStatsResponse stats;
//   service.CollectStats(&stats);
//   const std::string body = RenderPrometheusMetrics(stats);  // serve as kPrometheusContentType
//
// Every family is prefixed "graspd_", has "# HELP" and "# TYPE" lines, and is in base units
// (seconds, bytes): the millisecond histograms become "_seconds" histograms with cumulative
// "le" buckets (the bounds divided by 1000, the last one "+Inf"), "_sum" and "_count".
#pragma once

#include <string>

#include "absl/strings/string_view.h"
#include "graspd/v1/graspd.pb.h"

namespace graspd::server {

inline constexpr char kPrometheusContentType[] = "text/plain; version=0.0.4; charset=utf-8";

// The exposition text of `stats`, lines ending in '\n'.
std::string RenderPrometheusMetrics(const v1::GetServerStatsResponse& stats);

// `value` as the inside of a quoted label value: '\' -> "\\", '"' -> "\"", newline -> "\n".
std::string EscapeLabelValue(absl::string_view value);

// A sample value as the format spells it: the shortest text that reads back as `value`, and
// "+Inf", "-Inf", "NaN".
std::string FormatSampleValue(double value);

}  // namespace graspd::server
