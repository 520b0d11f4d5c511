#include "client/graspctl/batch_progress.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"

namespace graspd::cli {

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const int64_t s = static_cast<int64_t>(std::llround(seconds));
  if (s < 60) return absl::StrFormat("%ds", s);
  if (s < 3600) return absl::StrFormat("%dm%02ds", s / 60, s % 60);
  return absl::StrFormat("%dh%02dm", s / 3600, (s % 3600) / 60);
}

double PlansPerSecond(const BatchCounts& c) {
  if (c.finished() == 0 || !(c.elapsed_seconds > 0)) return 0.0;
  return static_cast<double>(c.finished()) / c.elapsed_seconds;
}

double EtaSeconds(const BatchCounts& c) {
  const int64_t left = c.total - c.finished();
  if (left <= 0) return 0.0;
  const double rate = PlansPerSecond(c);
  return rate > 0 ? static_cast<double>(left) / rate : -1.0;
}

std::string ProgressLine(const BatchCounts& c) {
  return absl::StrFormat("batch: %d/%d finished (%d failed), %.2f plans/s, elapsed %s, ETA %s",
                         c.finished(), c.total, c.failed, PlansPerSecond(c),
                         FormatDuration(c.elapsed_seconds), FormatDuration(EtaSeconds(c)));
}

std::string ProgressBar(const BatchCounts& c, int width) {
  const std::string tail =
      absl::StrFormat("  %d/%d  %d failed  %.2f plans/s  ETA %s", c.finished(), c.total, c.failed,
                      PlansPerSecond(c), FormatDuration(EtaSeconds(c)));
  const int bar = std::clamp(width - static_cast<int>(tail.size()) - 2, 0, 40);
  if (bar < 5) return tail.substr(0, std::max(0, width));
  const double fraction =
      c.total > 0 ? std::clamp(static_cast<double>(c.finished()) / c.total, 0.0, 1.0) : 1.0;
  const int filled = static_cast<int>(fraction * bar);
  return absl::StrFormat("[%s%s]%s", std::string(filled, '#'), std::string(bar - filled, '.'),
                         tail);
}

std::string SummaryLine(const BatchCounts& c) {
  return absl::StrFormat(
      "batch: %d planned, %d failed, %d skipped (already in the results), %d not started; wall "
      "%.1f s, %.2f plans/s",
      c.planned, c.failed, c.skipped, c.total - c.finished(), c.elapsed_seconds, PlansPerSecond(c));
}

void ProgressReporter::Update(const BatchCounts& counts) {
  std::lock_guard<std::mutex> lock(mutex_);
  last_ = counts;
  const double interval = terminal_ ? 0.2 : every_seconds_;
  if (last_drawn_ >= 0 && counts.elapsed_seconds - last_drawn_ < interval) return;
  // Off a terminal the first line waits a full interval: a short batch prints only its summary.
  if (!terminal_ && last_drawn_ < 0) {
    last_drawn_ = 0;
    if (counts.elapsed_seconds < interval) return;
  }
  last_drawn_ = counts.elapsed_seconds;
  Draw();
}

void ProgressReporter::Note(const std::string& line) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (bar_shown_) out_ << "\r\x1b[K";
  out_ << line << "\n";
  if (bar_shown_) out_ << ProgressBar(last_, width_);
  out_.flush();
}

void ProgressReporter::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (bar_shown_) out_ << "\r\x1b[K";
  bar_shown_ = false;
  out_.flush();
}

void ProgressReporter::Draw() {
  if (terminal_) {
    out_ << "\r" << ProgressBar(last_, width_) << "\x1b[K";
    bar_shown_ = true;
  } else {
    out_ << ProgressLine(last_) << "\n";
  }
  out_.flush();
}

}  // namespace graspd::cli
