#include "core/mesh/io/text_lines.h"

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"

namespace graspd {

TextLines::TextLines(absl::string_view text) : text_(text) {
  if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
}

bool TextLines::Next(absl::string_view* line) {
  if (pos_ >= text_.size()) return false;
  size_t end = text_.find_first_of("\r\n", pos_);
  if (end == absl::string_view::npos) end = text_.size();
  *line = text_.substr(pos_, end - pos_);
  pos_ = end;
  if (pos_ < text_.size()) {
    pos_ += text_.substr(pos_, 2) == "\r\n" ? 2 : 1;
  }
  ++line_number_;
  return true;
}

void LineTokens::SkipBlanks() {
  while (pos_ < line_.size() && IsBlank(line_[pos_])) ++pos_;
}

bool LineTokens::Next(absl::string_view* token) {
  SkipBlanks();
  const size_t start = pos_;
  while (pos_ < line_.size() && !IsBlank(line_[pos_])) ++pos_;
  *token = line_.substr(start, pos_ - start);
  return !token->empty();
}

bool LineTokens::AtEnd() {
  SkipBlanks();
  return pos_ >= line_.size();
}

absl::string_view LineTokens::Rest() {
  SkipBlanks();
  return line_.substr(pos_);
}

absl::string_view WithoutComment(absl::string_view line) { return line.substr(0, line.find('#')); }

std::string Printable(absl::string_view bytes) {
  constexpr size_t kShown = 40;
  if (bytes.size() <= kShown) return absl::CHexEscape(bytes);
  return absl::StrCat(absl::CHexEscape(bytes.substr(0, kShown)), "...");
}

}  // namespace graspd
