// A strict reader of the Prometheus text exposition format (0.0.4), for the tests of graspd's
// /metrics: every non-comment line is `name{label="value",...} value`, every family has one
// "# HELP" and one "# TYPE" line before its samples and its samples are contiguous, and every
// histogram series has cumulative buckets with ascending `le` ending in "+Inf", whose count
// equals its _count, and a _sum.
//
//   absl::StatusOr<PrometheusText> text = ParsePrometheusText(body);
//   ASSERT_TRUE(text.ok()) << text.status();
//   EXPECT_EQ(text->Value("graspd_requests_total", {{"rpc", "Plan"}, {"code", "OK"}}), 3);
#pragma once

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"

namespace graspd::server::testing {

using PrometheusLabels = std::map<std::string, std::string>;

struct PrometheusSample {
  std::string name;
  PrometheusLabels labels;
  double value = 0.0;
};

struct PrometheusFamily {
  std::string help;
  std::string type;
  std::vector<PrometheusSample> samples;
};

struct PrometheusText {
  std::map<std::string, PrometheusFamily> families;

  // The value of the sample `name` with exactly `labels`, if there is one.
  std::optional<double> Find(const std::string& name, const PrometheusLabels& labels = {}) const {
    for (const auto& [family_name, family] : families) {
      for (const PrometheusSample& sample : family.samples) {
        if (sample.name == name && sample.labels == labels) return sample.value;
      }
    }
    return std::nullopt;
  }
  // Find, or 0 when absent (a counter not yet seen).
  double Value(const std::string& name, const PrometheusLabels& labels = {}) const {
    return Find(name, labels).value_or(0.0);
  }
};

namespace prometheus_internal {

inline bool IsNameStart(char c) { return absl::ascii_isalpha(c) || c == '_' || c == ':'; }
inline bool IsName(absl::string_view name, bool label) {
  if (name.empty() || !IsNameStart(name[0]) || (label && name[0] == ':')) return false;
  for (char c : name) {
    if (!(IsNameStart(c) || absl::ascii_isdigit(c)) || (label && c == ':')) return false;
  }
  return true;
}

inline std::optional<double> ParseValue(absl::string_view text) {
  if (text == "+Inf" || text == "Inf") return HUGE_VAL;
  if (text == "-Inf") return -HUGE_VAL;
  if (text == "NaN") return std::nan("");
  if (text.empty()) return std::nullopt;
  if (text[0] == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

// `name{labels} value` (no timestamp: graspd sends none).
inline absl::StatusOr<PrometheusSample> ParseSample(absl::string_view line) {
  PrometheusSample sample;
  size_t i = 0;
  while (i < line.size() && line[i] != '{' && line[i] != ' ') ++i;
  sample.name = std::string(line.substr(0, i));
  if (!IsName(sample.name, false)) return absl::InvalidArgumentError("bad metric name");
  if (i < line.size() && line[i] == '{') {
    ++i;
    while (true) {
      if (i < line.size() && line[i] == '}') {
        ++i;
        break;
      }
      size_t eq = line.find('=', i);
      if (eq == absl::string_view::npos) return absl::InvalidArgumentError("label without =");
      const std::string label(line.substr(i, eq - i));
      if (!IsName(label, true)) return absl::InvalidArgumentError("bad label name " + label);
      i = eq + 1;
      if (i >= line.size() || line[i] != '"') return absl::InvalidArgumentError("unquoted label");
      ++i;
      std::string value;
      while (true) {
        if (i >= line.size()) return absl::InvalidArgumentError("unterminated label value");
        const char c = line[i++];
        if (c == '"') break;
        if (c == '\n') return absl::InvalidArgumentError("raw newline in a label value");
        if (c != '\\') {
          value += c;
          continue;
        }
        if (i >= line.size()) return absl::InvalidArgumentError("dangling backslash");
        const char e = line[i++];
        if (e == 'n') {
          value += '\n';
        } else if (e == '\\' || e == '"') {
          value += e;
        } else {
          return absl::InvalidArgumentError(absl::StrCat("bad escape \\", std::string(1, e)));
        }
      }
      if (!sample.labels.emplace(label, value).second) {
        return absl::InvalidArgumentError("label given twice: " + label);
      }
      if (i < line.size() && line[i] == ',') ++i;
    }
  }
  if (i >= line.size() || line[i] != ' ')
    return absl::InvalidArgumentError("no space before value");
  const std::optional<double> value = ParseValue(line.substr(i + 1));
  if (!value) return absl::InvalidArgumentError("bad value");
  sample.value = *value;
  return sample;
}

// The family a sample belongs to: its name, or for a histogram's series the base name.
inline std::string FamilyOf(const PrometheusText& text, const std::string& name) {
  for (absl::string_view suffix : {"_bucket", "_sum", "_count"}) {
    if (!absl::EndsWith(name, suffix)) continue;
    const std::string base = name.substr(0, name.size() - suffix.size());
    auto it = text.families.find(base);
    if (it != text.families.end() && it->second.type == "histogram") return base;
  }
  return name;
}

inline absl::Status CheckHistogram(const std::string& name, const PrometheusFamily& family) {
  struct Series {
    std::vector<std::pair<double, double>> buckets;  // (le, count) in order
    std::optional<double> sum, count;
  };
  std::map<PrometheusLabels, Series> series;
  for (const PrometheusSample& sample : family.samples) {
    PrometheusLabels labels = sample.labels;
    if (sample.name == name + "_bucket") {
      auto le = labels.find("le");
      if (le == labels.end()) return absl::InvalidArgumentError(name + "_bucket without le");
      const std::optional<double> bound = ParseValue(le->second);
      if (!bound) return absl::InvalidArgumentError(name + ": bad le " + le->second);
      labels.erase(le);
      series[labels].buckets.emplace_back(*bound, sample.value);
    } else if (sample.name == name + "_sum") {
      series[labels].sum = sample.value;
    } else if (sample.name == name + "_count") {
      series[labels].count = sample.value;
    } else {
      return absl::InvalidArgumentError(sample.name + " in histogram " + name);
    }
  }
  for (const auto& [labels, s] : series) {
    if (s.buckets.empty() || !s.sum || !s.count) {
      return absl::InvalidArgumentError(name + ": a series lacks buckets, _sum or _count");
    }
    for (size_t i = 1; i < s.buckets.size(); ++i) {
      if (!(s.buckets[i - 1].first < s.buckets[i].first)) {
        return absl::InvalidArgumentError(name + ": le not ascending");
      }
      if (s.buckets[i].second < s.buckets[i - 1].second) {
        return absl::InvalidArgumentError(name + ": buckets not cumulative");
      }
    }
    if (!std::isinf(s.buckets.back().first)) {
      return absl::InvalidArgumentError(name + ": the last bucket is not le=\"+Inf\"");
    }
    if (s.buckets.back().second != *s.count) {
      return absl::InvalidArgumentError(name + ": the +Inf bucket differs from _count");
    }
  }
  return absl::OkStatus();
}

}  // namespace prometheus_internal

inline absl::StatusOr<PrometheusText> ParsePrometheusText(absl::string_view body) {
  using namespace prometheus_internal;  // NOLINT: the helpers above
  PrometheusText text;
  if (!body.empty() && body.back() != '\n') {
    return absl::InvalidArgumentError("the text does not end in a newline");
  }
  std::set<std::string> finished;  // families whose samples have ended
  std::string current;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(body, '\n')) {
    ++line_number;
    const auto error = [&](absl::string_view what) {
      return absl::InvalidArgumentError(
          absl::StrCat("line ", line_number, ": ", what, ": \"", line, "\""));
    };
    if (line.empty()) continue;
    if (line[0] == '#') {
      const std::vector<std::string> words = absl::StrSplit(line, absl::MaxSplits(' ', 3));
      if (words.size() < 3 || (words[1] != "HELP" && words[1] != "TYPE")) continue;  // comment
      const std::string& name = words[2];
      if (!IsName(name, false)) return error("bad family name");
      PrometheusFamily& family = text.families[name];
      if (!family.samples.empty()) return error("HELP/TYPE after the family's samples");
      const std::string rest = words.size() > 3 ? words[3] : "";
      if (words[1] == "HELP") {
        if (!family.help.empty()) return error("second HELP");
        if (rest.empty()) return error("empty HELP");
        family.help = rest;
      } else {
        if (!family.type.empty()) return error("second TYPE");
        static const std::set<std::string> kTypes = {"counter", "gauge", "histogram", "summary",
                                                     "untyped"};
        if (kTypes.count(rest) == 0) return error("unknown TYPE");
        family.type = rest;
      }
      continue;
    }
    absl::StatusOr<PrometheusSample> sample = ParseSample(line);
    if (!sample.ok()) return error(sample.status().message());
    const std::string family_name = FamilyOf(text, sample->name);
    auto it = text.families.find(family_name);
    if (it == text.families.end() || it->second.help.empty() || it->second.type.empty()) {
      return error("a sample of a family without HELP and TYPE");
    }
    if (family_name != current) {
      if (finished.count(family_name) != 0) return error("the family's samples are split");
      if (!current.empty()) finished.insert(current);
      current = family_name;
    }
    if (it->second.type == "counter" && !absl::EndsWith(family_name, "_total")) {
      return error("a counter not named *_total");
    }
    it->second.samples.push_back(*std::move(sample));
  }
  for (const auto& [name, family] : text.families) {
    if (family.help.empty() || family.type.empty()) {
      return absl::InvalidArgumentError(name + " lacks HELP or TYPE");
    }
    if (family.type == "histogram") {
      if (absl::Status s = CheckHistogram(name, family); !s.ok()) return s;
    }
  }
  return text;
}

}  // namespace graspd::server::testing
