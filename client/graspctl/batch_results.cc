#include "client/graspctl/batch_results.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace graspd::cli {

std::string ResumeKey(const std::string& mesh, const nlohmann::json& parameters) {
  return absl::StrCat(mesh, "\n", JsonLine(parameters));
}

std::string JsonLine(const nlohmann::json& row) {
  return row.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json ErrorJson(const absl::Status& status) {
  return {{"code", absl::StatusCodeToString(status.code())},
          {"message", std::string(status.message())}};
}

absl::StatusOr<ResultsScan> ScanResults(const std::string& path) {
  ResultsScan scan;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (!std::filesystem::exists(path)) return scan;
    return absl::InvalidArgumentError(absl::StrCat("cannot read ", path));
  }
  std::string line;
  uint64_t offset = 0;
  while (std::getline(in, line)) {
    const bool complete = !in.eof();  // getline stopped at a newline
    const uint64_t start = offset;
    offset += line.size() + (complete ? 1 : 0);
    const nlohmann::json row = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    const bool is_row =
        !row.is_discarded() && row.is_object() && row.contains("mesh") && row["mesh"].is_string();
    if (!complete) {
      // A row is one object: a prefix of it that parses is the whole of it.
      if (!is_row) {
        scan.truncated_tail = true;
        scan.keep_bytes = start;
        break;
      }
      scan.missing_newline = true;
    }
    if (!is_row) {
      if (line.find_first_not_of(" \t\r") != std::string::npos) ++scan.bad_lines;
      continue;
    }
    if (row.contains("result") && !row.contains("error")) {
      ++scan.result_rows;
      scan.planned.insert(
          ResumeKey(row["mesh"].get<std::string>(), row.value("parameters", nlohmann::json())));
    } else {
      ++scan.error_rows;
    }
  }
  if (!scan.truncated_tail) scan.keep_bytes = offset;
  return scan;
}

absl::StatusOr<std::unique_ptr<ResultsWriter>> ResultsWriter::Open(const std::string& path,
                                                                   const ResultsScan& scan) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot open ", path, " for appending: ", std::strerror(errno)));
  }
  std::unique_ptr<ResultsWriter> writer(new ResultsWriter(fd, path));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    return absl::FailedPreconditionError(
        absl::StrCat(path, " is being written by another graspctl batch; wait for it to end"));
  }
  if (scan.truncated_tail && ::ftruncate(fd, static_cast<off_t>(scan.keep_bytes)) != 0) {
    return absl::InternalError(
        absl::StrCat("cannot cut the unfinished last line of ", path, ": ", std::strerror(errno)));
  }
  if (scan.missing_newline) {
    if (absl::Status s = writer->WriteAll("\n"); !s.ok()) return s;
  }
  return writer;
}

ResultsWriter::~ResultsWriter() { ::close(fd_); }

absl::Status ResultsWriter::Append(const nlohmann::json& row) {
  const std::string bytes = JsonLine(row) + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  return WriteAll(bytes);
}

absl::Status ResultsWriter::WriteAll(const std::string& bytes) {
  // One write(2) per row on an O_APPEND descriptor: no user-space buffer to lose in a crash.
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      return absl::InternalError(absl::StrCat("cannot write ", path_, ": ", std::strerror(errno)));
    }
    done += static_cast<size_t>(n);
  }
  return absl::OkStatus();
}

}  // namespace graspd::cli
