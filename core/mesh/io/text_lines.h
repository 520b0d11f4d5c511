// Lines and whitespace-separated tokens of the text formats, with line numbers for messages.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "absl/strings/string_view.h"

namespace graspd {

// Splits text into lines ending at "\n", "\r\n" or "\r" (Unix, Windows and old Mac files). A
// UTF-8 byte-order mark before the first line is skipped: editors on Windows write one.
class TextLines {
 public:
  explicit TextLines(absl::string_view text);

  // The next line without its line end; false once the text is used up.
  bool Next(absl::string_view* line);
  // 1-based number of the line Next returned last.
  int64_t line_number() const { return line_number_; }
  // The text not yet returned.
  absl::string_view rest() const { return text_.substr(pos_); }

 private:
  absl::string_view text_;
  size_t pos_ = 0;
  int64_t line_number_ = 0;
};

// Space, tab, vertical tab or form feed: what separates tokens on a line.
inline bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

// The whitespace-separated tokens of one line.
class LineTokens {
 public:
  explicit LineTokens(absl::string_view line) : line_(line) {}

  // The next token; false (and *token empty) when none is left.
  bool Next(absl::string_view* token);
  // Whether only blanks are left.
  bool AtEnd();
  // The rest of the line after the tokens taken so far, leading blanks removed.
  absl::string_view Rest();

 private:
  void SkipBlanks();

  absl::string_view line_;
  size_t pos_ = 0;
};

// `line` up to its first '#' (a comment in OBJ and OFF).
absl::string_view WithoutComment(absl::string_view line);

// A file's bytes as an error message quotes them: the first 40, with control bytes, quotes and
// non-ASCII bytes escaped (\x01), so a message about a hostile file stays one line of text.
std::string Printable(absl::string_view bytes);

}  // namespace graspd
