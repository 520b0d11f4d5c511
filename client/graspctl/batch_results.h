// The JSON Lines file `graspctl batch` appends one row per mesh to, and the scan of it that lets
// a rerun skip what is already planned.
//
// A row: {"mesh": path, "mesh_id": sha256, "parameters": {...}, "result": <plan --json>,
// "server": "HOST:PORT" | "in-process", "seconds": wall, "attempts": n}, or the same with
// "error": {"code": "INVALID_ARGUMENT", "message": ...} instead of "result".
#pragma once

#include <cstdint>
#include <mutex>
#include <set>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"

namespace graspd::cli {

// What identifies a plan in the file: the mesh path and every parameter that decides the answer.
std::string ResumeKey(const std::string& mesh, const nlohmann::json& parameters);

// One line of JSON (invalid UTF-8 replaced, never an exception), without the newline.
std::string JsonLine(const nlohmann::json& row);

// An error row's "error" object: {"code": "INVALID_ARGUMENT", "message": ...}.
nlohmann::json ErrorJson(const absl::Status& status);

struct ResultsScan {
  std::set<std::string> planned;  // ResumeKey of every row with a result
  int64_t result_rows = 0;
  int64_t error_rows = 0;
  int64_t bad_lines = 0;  // complete lines that are not a row (left as they are)
  // A last line cut short (a crash mid-write): the file is to be cut back to `keep_bytes`.
  bool truncated_tail = false;
  // The last row is complete but its newline is missing: one is to be added before appending.
  bool missing_newline = false;
  uint64_t keep_bytes = 0;
};

// Reads `path` (a missing file is an empty scan). InvalidArgument if it cannot be read.
absl::StatusOr<ResultsScan> ScanResults(const std::string& path);

// Appends rows to the results file, one write and flush per row (a crash loses at most the row
// being written), from any thread. Holds an exclusive lock on the file, so that two batches
// cannot interleave their rows.
class ResultsWriter {
 public:
  // Opens (creates) `path` for appending, first repairing what `scan` found at its end.
  static absl::StatusOr<std::unique_ptr<ResultsWriter>> Open(const std::string& path,
                                                             const ResultsScan& scan);
  ~ResultsWriter();
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  absl::Status Append(const nlohmann::json& row);

 private:
  ResultsWriter(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  absl::Status WriteAll(const std::string& bytes);

  std::mutex mutex_;
  int fd_;
  std::string path_;
};

}  // namespace graspd::cli
