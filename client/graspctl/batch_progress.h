// How `graspctl batch` reports: counts, rate and ETA as a progress bar redrawn in place on a
// terminal, as a line every few seconds otherwise, and the summary at the end.
#pragma once

#include <cstdint>
#include <mutex>
#include <ostream>
#include <string>

namespace graspd::cli {

struct BatchCounts {
  int64_t total = 0;    // meshes to plan in this run (skipped ones excluded)
  int64_t planned = 0;  // with a result row written in this run
  int64_t failed = 0;   // with an error row written in this run
  int64_t skipped = 0;  // already planned in the results file
  double elapsed_seconds = 0.0;

  int64_t finished() const { return planned + failed; }
};

// "42s", "3m05s", "2h03m"; "--" for a negative or non-finite value.
std::string FormatDuration(double seconds);
// Finished rows per second of this run (0 before the first).
double PlansPerSecond(const BatchCounts& counts);
// Seconds until every mesh is finished at the rate so far; negative when unknown.
double EtaSeconds(const BatchCounts& counts);

// "batch: 12/40 finished (1 failed), 3.20 plans/s, elapsed 4s, ETA 9s".
std::string ProgressLine(const BatchCounts& counts);
// "[######......]  12/40  1 failed  3.20 plans/s  ETA 9s", at most `width` characters.
std::string ProgressBar(const BatchCounts& counts, int width);
// The closing line: planned, failed, skipped, wall time and rate.
std::string SummaryLine(const BatchCounts& counts);

// Writes progress to `out` (stderr): on a terminal the bar, redrawn at most every 0.2 s; else a
// line every `every_seconds`. Thread-safe.
class ProgressReporter {
 public:
  ProgressReporter(std::ostream& out, bool terminal, double every_seconds, int width)
      : out_(out), terminal_(terminal), every_seconds_(every_seconds), width_(width) {}
  // Redraws / prints if it is time to.
  void Update(const BatchCounts& counts);
  // A line of its own (a failed mesh), above the bar.
  void Note(const std::string& line);
  // Removes the bar (before the summary).
  void Finish();

 private:
  void Draw();

  std::mutex mutex_;
  std::ostream& out_;
  const bool terminal_;
  const double every_seconds_;
  const int width_;
  BatchCounts last_;
  double last_drawn_ = -1.0;
  bool bar_shown_ = false;
};

}  // namespace graspd::cli
