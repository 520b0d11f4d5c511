#include "core/mesh/io/ply_reader.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/mesh/io/compressed_input.h"
#include "core/mesh/io/decimal_numbers.h"
#include "core/mesh/io/text_lines.h"

namespace graspd {
namespace {

enum class Encoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

enum class Type { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<Type> ParseType(absl::string_view name) {
  if (name == "char" || name == "int8") return Type::kInt8;
  if (name == "uchar" || name == "uint8") return Type::kUint8;
  if (name == "short" || name == "int16") return Type::kInt16;
  if (name == "ushort" || name == "uint16") return Type::kUint16;
  if (name == "int" || name == "int32") return Type::kInt32;
  if (name == "uint" || name == "uint32") return Type::kUint32;
  if (name == "float" || name == "float32") return Type::kFloat32;
  if (name == "double" || name == "float64") return Type::kFloat64;
  return std::nullopt;
}

int64_t SizeOf(Type type) {
  switch (type) {
    case Type::kInt8:
    case Type::kUint8:
      return 1;
    case Type::kInt16:
    case Type::kUint16:
      return 2;
    case Type::kInt32:
    case Type::kUint32:
    case Type::kFloat32:
      return 4;
    case Type::kFloat64:
      return 8;
  }
  return 8;
}

bool IsInteger(Type type) { return type != Type::kFloat32 && type != Type::kFloat64; }

// The range of an integer type, for ASCII values.
bool FitsType(int64_t value, Type type) {
  switch (type) {
    case Type::kInt8:
      return value >= -128 && value <= 127;
    case Type::kUint8:
      return value >= 0 && value <= 255;
    case Type::kInt16:
      return value >= -32768 && value <= 32767;
    case Type::kUint16:
      return value >= 0 && value <= 65535;
    case Type::kInt32:
      return value >= std::numeric_limits<int32_t>::min() &&
             value <= std::numeric_limits<int32_t>::max();
    case Type::kUint32:
      return value >= 0 && value <= std::numeric_limits<uint32_t>::max();
    default:
      return true;
  }
}

// What a property is for the mesh.
enum class Role { kIgnored, kX, kY, kZ, kFaceIndices };

struct Property {
  std::string name;
  bool is_list = false;
  Type count_type = Type::kUint8;  // lists only
  Type value_type = Type::kFloat32;
  Role role = Role::kIgnored;
};

struct Element {
  std::string name;
  int64_t count = 0;
  std::vector<Property> properties;
  int64_t header_line = 0;
};

struct Header {
  Encoding encoding = Encoding::kAscii;
  std::vector<Element> elements;
  int vertex_element = -1;
  int face_element = -1;
  size_t data_offset = 0;  // first byte after end_header's line
  int64_t data_line = 0;   // number of end_header's line (ASCII data lines follow it)
};

absl::Status HeaderError(int64_t line, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("PLY header line ", line, ": ", what));
}

absl::Status ReadFormatLine(LineTokens& tokens, int64_t line, Header& header) {
  absl::string_view encoding, version;
  tokens.Next(&encoding);
  if (encoding == "ascii") {
    header.encoding = Encoding::kAscii;
  } else if (encoding == "binary_little_endian") {
    header.encoding = Encoding::kBinaryLittleEndian;
  } else if (encoding == "binary_big_endian") {
    header.encoding = Encoding::kBinaryBigEndian;
  } else {
    return HeaderError(line, absl::StrCat("the format `", Printable(encoding),
                                          "` is not ascii, binary_little_endian or "
                                          "binary_big_endian"));
  }
  if (!tokens.Next(&version) || !tokens.AtEnd()) {
    return HeaderError(line, "expected `format <encoding> <version>`");
  }
  return absl::OkStatus();
}

absl::Status ReadElementLine(LineTokens& tokens, int64_t line, Header& header) {
  absl::string_view name, count_text;
  if (!tokens.Next(&name) || !tokens.Next(&count_text) || !tokens.AtEnd()) {
    return HeaderError(line, "expected `element <name> <count>`");
  }
  const bool digits_only = count_text.find_first_not_of("0123456789") == absl::string_view::npos;
  const std::optional<int64_t> count = ParseInteger(count_text);
  if (!digits_only || !count) {
    return HeaderError(
        line, absl::StrCat("the count `", Printable(count_text), "` of element `", Printable(name),
                           "` is not a non-negative decimal integer"));
  }
  Element element;
  element.name = std::string(name);
  element.count = *count;
  element.header_line = line;
  const int index = static_cast<int>(header.elements.size());
  if (name == "vertex" || name == "face") {
    int& slot = name == "vertex" ? header.vertex_element : header.face_element;
    if (slot >= 0)
      return HeaderError(line, absl::StrCat("a second `", Printable(name), "` element"));
    slot = index;
  }
  header.elements.push_back(std::move(element));
  return absl::OkStatus();
}

absl::Status ReadPropertyLine(LineTokens& tokens, int64_t line, Header& header) {
  if (header.elements.empty()) {
    return HeaderError(line, "a property before any element");
  }
  Element& element = header.elements.back();
  const bool is_vertex = static_cast<int>(header.elements.size()) - 1 == header.vertex_element;
  const bool is_face = static_cast<int>(header.elements.size()) - 1 == header.face_element;
  Property property;
  absl::string_view first, name;
  tokens.Next(&first);
  if (first == "list") {
    absl::string_view count_name, value_name;
    if (!tokens.Next(&count_name) || !tokens.Next(&value_name) || !tokens.Next(&name) ||
        !tokens.AtEnd()) {
      return HeaderError(line, "expected `property list <count type> <value type> <name>`");
    }
    const std::optional<Type> count_type = ParseType(count_name);
    const std::optional<Type> value_type = ParseType(value_name);
    if (!count_type || !value_type) {
      return HeaderError(line, absl::StrCat("unknown property type `",
                                            Printable(count_type ? value_name : count_name), "`"));
    }
    if (!IsInteger(*count_type)) {
      return HeaderError(
          line, absl::StrCat("the list length type of `", Printable(name), "` is `",
                             Printable(count_name), "`; a list length must be an integer"));
    }
    property.is_list = true;
    property.count_type = *count_type;
    property.value_type = *value_type;
    if (is_face && (name == "vertex_indices" || name == "vertex_index")) {
      if (!IsInteger(*value_type)) {
        return HeaderError(
            line, absl::StrCat("the face indices `", Printable(name), "` are of type `",
                               Printable(value_name), "`; vertex indices must be integers"));
      }
      property.role = Role::kFaceIndices;
    }
  } else {
    const std::optional<Type> type = ParseType(first);
    if (!type || !tokens.Next(&name) || !tokens.AtEnd()) {
      return HeaderError(line, absl::StrCat("expected `property <type> <name>` with a type of "
                                            "char uchar short ushort int uint float double "
                                            "(or int8 .. float64), found `",
                                            Printable(first), "`"));
    }
    property.value_type = *type;
    if (is_vertex) {
      if (name == "x") property.role = Role::kX;
      if (name == "y") property.role = Role::kY;
      if (name == "z") property.role = Role::kZ;
    }
  }
  property.name = std::string(name);
  // Only the few properties we use are looked up (a header may list thousands of others).
  for (size_t i = 0; property.role != Role::kIgnored && i < element.properties.size(); ++i) {
    if (element.properties[i].role == property.role) {
      return HeaderError(line,
                         absl::StrCat("element `", Printable(element.name), "` has a second `",
                                      Printable(property.name), "` property"));
    }
  }
  element.properties.push_back(std::move(property));
  return absl::OkStatus();
}

// Why no header line was `end_header`. The keyword glued to the data or to a property line
// (both crashed assimp) gets a message of its own.
absl::Status IncompleteHeaderError(absl::string_view bytes, int64_t lines) {
  if (lines == 0 || !absl::StartsWithIgnoreCase(bytes, "ply")) {
    return absl::InvalidArgumentError("PLY byte offset 0: a PLY file starts with a line `ply`");
  }
  const size_t at = bytes.find("end_header");
  if (at == absl::string_view::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat("PLY header is incomplete: no `end_header` line after line ", lines));
  }
  if (bytes[at - 1] != '\n') {
    return absl::InvalidArgumentError(
        absl::StrCat("PLY byte offset ", at,
                     ": end_header does not start a line of its own; the header is incomplete"));
  }
  return absl::InvalidArgumentError(
      absl::StrCat("PLY byte offset ", at,
                   ": end_header is not followed by a line break; the header is incomplete"));
}

absl::StatusOr<Header> ReadHeader(absl::string_view bytes) {
  Header header;
  // Header lines end at LF (a CR before it is dropped): binary data follows the last one, so
  // a lone CR cannot end a header line.
  size_t pos = 0;
  int64_t line_number = 0;
  bool ended = false;
  while (pos < bytes.size()) {
    const size_t end = bytes.find('\n', pos);
    if (end == absl::string_view::npos) break;
    absl::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line_number == 1) {
      // In any case: the loader has always taken "PLY" and "plY" (as assimp does).
      if (!absl::EqualsIgnoreCase(line, "ply")) {
        return HeaderError(1, "a PLY file starts with a line `ply`");
      }
      continue;
    }
    LineTokens tokens(line);
    absl::string_view keyword;
    tokens.Next(&keyword);
    if (keyword == "end_header") {
      if (!tokens.AtEnd()) return HeaderError(line_number, "text after end_header");
      ended = true;
      break;
    }
    if (keyword == "format") {
      RETURN_IF_ERROR(ReadFormatLine(tokens, line_number, header));
    } else if (keyword == "element") {
      RETURN_IF_ERROR(ReadElementLine(tokens, line_number, header));
    } else if (keyword == "property") {
      RETURN_IF_ERROR(ReadPropertyLine(tokens, line_number, header));
    } else if (keyword != "comment" && keyword != "obj_info" && !keyword.empty()) {
      return HeaderError(line_number,
                         absl::StrCat("`", Printable(keyword),
                                      "` is not a PLY header line (expected format, element, "
                                      "property, comment, obj_info or end_header)"));
    }
  }
  if (!ended) return IncompleteHeaderError(bytes, line_number);
  if (header.vertex_element < 0) {
    return absl::InvalidArgumentError("PLY header: there is no `vertex` element");
  }
  const Element& vertex = header.elements[header.vertex_element];
  for (Role role : {Role::kX, Role::kY, Role::kZ}) {
    bool found = false;
    for (const Property& p : vertex.properties) found = found || p.role == role;
    if (!found) {
      return HeaderError(vertex.header_line,
                         "the `vertex` element needs scalar properties x, y and z");
    }
  }
  if (vertex.count > std::numeric_limits<int32_t>::max()) {
    return HeaderError(vertex.header_line,
                       absl::StrCat(vertex.count, " vertices, more than 2^31 - 1"));
  }
  if (header.face_element >= 0) {
    const Element& face = header.elements[header.face_element];
    bool found = false;
    for (const Property& p : face.properties) found = found || p.role == Role::kFaceIndices;
    if (!found) {
      return HeaderError(face.header_line,
                         "the `face` element needs a list property `vertex_indices`");
    }
  }
  header.data_offset = pos;
  header.data_line = line_number;
  return header;
}

// The least number of data bytes the header's elements need: binary, the scalars and list
// lengths of every record; ASCII, one character and one separator per value.
absl::Status CheckCountsAgainstData(const Header& header, size_t available) {
  // ASCII: the last line may lack its line end.
  const long double budget =
      static_cast<long double>(available) + (header.encoding == Encoding::kAscii ? 1 : 0);
  long double needed = 0;
  for (const Element& element : header.elements) {
    int64_t per_record = 0;
    for (const Property& p : element.properties) {
      per_record +=
          header.encoding == Encoding::kAscii ? 2 : SizeOf(p.is_list ? p.count_type : p.value_type);
    }
    needed += static_cast<long double>(per_record) * static_cast<long double>(element.count);
  }
  if (needed > budget) {
    return absl::InvalidArgumentError(
        absl::StrCat("PLY header: the element counts need at least ", static_cast<double>(needed),
                     " bytes of data, but only ", available,
                     " follow the header; the counts are wrong or the file is truncated"));
  }
  return absl::OkStatus();
}

// ---------------------------------------------------------------------------------------------
// Records. A source gives the values of one record after another and says where it is.

class BinarySource {
 public:
  BinarySource(absl::string_view bytes, size_t offset, bool big_endian)
      : bytes_(bytes), pos_(offset), big_endian_(big_endian) {}

  absl::Status BeginRecord(const Element& element, int64_t record) {
    element_ = &element;
    record_ = record;
    return absl::OkStatus();
  }
  absl::Status EndRecord() { return absl::OkStatus(); }

  absl::StatusOr<double> Number(Type type, const Property& p) {
    value_offset_ = pos_;
    if (bytes_.size() - pos_ < static_cast<size_t>(SizeOf(type))) {
      return Error(absl::StrCat("the file ends inside property `", Printable(p.name), "` (",
                                SizeOf(type), " bytes expected, ", bytes_.size() - pos_, " left)"));
    }
    switch (type) {
      case Type::kInt8:
        return Read<int8_t>();
      case Type::kUint8:
        return Read<uint8_t>();
      case Type::kInt16:
        return Read<int16_t>();
      case Type::kUint16:
        return Read<uint16_t>();
      case Type::kInt32:
        return Read<int32_t>();
      case Type::kUint32:
        return Read<uint32_t>();
      case Type::kFloat32:
        return Read<float>();
      case Type::kFloat64:
        return Read<double>();
    }
    return 0.0;
  }

  // Whether `length` values of `type` fit in what is left (checked before a list is read).
  bool Holds(int64_t length, Type type) const {
    return static_cast<long double>(length) * SizeOf(type) <=
           static_cast<long double>(bytes_.size() - pos_);
  }
  size_t left() const { return bytes_.size() - pos_; }
  absl::Status Skip(int64_t length, Type type, const Property&) {
    pos_ += static_cast<size_t>(length * SizeOf(type));
    return absl::OkStatus();
  }

  // An error at the value read last.
  absl::Status Error(absl::string_view what) const {
    return absl::InvalidArgumentError(absl::StrCat("PLY byte offset ", value_offset_, " (",
                                                   Printable(element_->name), " ", record_,
                                                   "): ", what));
  }

 private:
  template <typename T>
  double Read() {
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    // Every platform graspd builds on is little-endian.
    if (big_endian_) {
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
    }
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return static_cast<double>(value);
  }

  absl::string_view bytes_;
  size_t pos_;
  bool big_endian_;
  size_t value_offset_ = 0;
  const Element* element_ = nullptr;
  int64_t record_ = 0;
};

class AsciiSource {
 public:
  AsciiSource(absl::string_view data, int64_t first_line)
      : lines_(data), first_line_(first_line), tokens_(absl::string_view()) {}

  absl::Status BeginRecord(const Element& element, int64_t record) {
    element_ = &element;
    record_ = record;
    absl::string_view line;
    do {
      if (!lines_.Next(&line)) {
        return absl::InvalidArgumentError(
            absl::StrCat("PLY line ", line_number(), ": the file ends before ",
                         Printable(element.name), " ", record, " (the header declares ",
                         element.count, "); it is truncated or the count is wrong"));
      }
    } while (LineTokens(line).AtEnd());
    tokens_ = LineTokens(line);
    return absl::OkStatus();
  }

  absl::Status EndRecord() {
    if (!tokens_.AtEnd()) {
      return Error(absl::StrCat("more values than the ", element_->properties.size(),
                                " properties of `", Printable(element_->name), "` (next: `",
                                Printable(tokens_.Rest()), "`)"));
    }
    return absl::OkStatus();
  }

  absl::StatusOr<double> Number(Type type, const Property& p) {
    absl::string_view token;
    if (!tokens_.Next(&token)) {
      return Error(absl::StrCat("the record ends before property `", Printable(p.name), "`"));
    }
    if (IsInteger(type)) {
      const std::optional<int64_t> value = ParseInteger(token);
      if (!value || !FitsType(*value, type)) {
        return Error(absl::StrCat("`", Printable(token), "` (property `", Printable(p.name),
                                  "`) is not a number of its integer type"));
      }
      return static_cast<double>(*value);
    }
    const std::optional<double> value = ParseDecimal(token);
    if (!value) {
      return Error(absl::StrCat("`", Printable(token), "` (property `", Printable(p.name),
                                "`) is not a number"));
    }
    return *value;
  }

  // A list's values are on its line: each needs at least one character and a blank.
  bool Holds(int64_t length, Type) {
    return static_cast<size_t>(length) <= tokens_.Rest().size() / 2 + 1;
  }
  size_t left() { return tokens_.Rest().size(); }
  absl::Status Skip(int64_t length, Type type, const Property& p) {
    for (int64_t k = 0; k < length; ++k) RETURN_IF_ERROR(Number(type, p).status());
    return absl::OkStatus();
  }

  // What follows the last record must be blank: more would mean the counts are wrong.
  absl::Status CheckNothingAfterRecords() {
    for (absl::string_view line; lines_.Next(&line);) {
      LineTokens tokens(line);
      if (!tokens.AtEnd()) {
        return absl::InvalidArgumentError(
            absl::StrCat("PLY line ", line_number(), ": `", Printable(tokens.Rest()),
                         "` after the last record the header declares; the counts are wrong"));
      }
    }
    return absl::OkStatus();
  }

  absl::Status Error(absl::string_view what) const {
    return absl::InvalidArgumentError(absl::StrCat(
        "PLY line ", line_number(), " (", Printable(element_->name), " ", record_, "): ", what));
  }

 private:
  int64_t line_number() const { return first_line_ + lines_.line_number(); }

  TextLines lines_;
  int64_t first_line_;
  LineTokens tokens_;
  const Element* element_ = nullptr;
  int64_t record_ = 0;
};

template <typename Source>
absl::Status ReadElement(Source& source, const Element& element, bool is_vertex_element,
                         int64_t vertices, PolygonSoup& soup) {
  if (element.properties.empty()) return absl::OkStatus();  // records without values
  for (int64_t record = 0; record < element.count; ++record) {
    RETURN_IF_ERROR(source.BeginRecord(element, record));
    Vec3 position = Vec3::Zero();
    for (const Property& p : element.properties) {
      if (!p.is_list) {
        ASSIGN_OR_RETURN(const double value, source.Number(p.value_type, p));
        if (p.role == Role::kIgnored) continue;
        if (!std::isfinite(value)) {
          return source.Error(absl::StrCat("a non-finite coordinate (", value, ")"));
        }
        position[static_cast<int>(p.role) - static_cast<int>(Role::kX)] = value;
        continue;
      }
      ASSIGN_OR_RETURN(const double length_value, source.Number(p.count_type, p));
      if (length_value < 0) {
        return source.Error(absl::StrCat("the list `", Printable(p.name),
                                         "` has the negative length ", length_value));
      }
      const int64_t length = static_cast<int64_t>(length_value);
      if (!source.Holds(length, p.value_type)) {
        return source.Error(absl::StrCat("a list of ", length, " values of ", SizeOf(p.value_type),
                                         " bytes does not fit in the ", source.left(),
                                         " bytes left; the file is truncated, or its element "
                                         "counts or list lengths are wrong: upload the whole "
                                         "file or fix them"));
      }
      if (p.role != Role::kFaceIndices) {
        RETURN_IF_ERROR(source.Skip(length, p.value_type, p));
        continue;
      }
      for (int64_t k = 0; k < length; ++k) {
        ASSIGN_OR_RETURN(const double index, source.Number(p.value_type, p));
        if (index < 0 || index >= static_cast<double>(vertices)) {
          return source.Error(absl::StrCat("face ", record, " refers to vertex ",
                                           static_cast<int64_t>(index), ", but there are ",
                                           vertices, " vertices (0-based indices)"));
        }
        soup.corners.push_back(static_cast<int32_t>(index));
      }
      soup.EndPolygon();
    }
    RETURN_IF_ERROR(source.EndRecord());
    if (is_vertex_element) soup.vertices.push_back(position);
  }
  return absl::OkStatus();
}

template <typename Source>
absl::StatusOr<PolygonSoup> ReadRecords(Source& source, const Header& header) {
  PolygonSoup soup;
  const int64_t vertices = header.elements[header.vertex_element].count;
  soup.vertices.reserve(static_cast<size_t>(vertices));  // the counts fit the bytes (checked)
  if (header.face_element >= 0) {
    soup.polygon_starts.reserve(static_cast<size_t>(header.elements[header.face_element].count) +
                                1);
  }
  for (size_t e = 0; e < header.elements.size(); ++e) {
    RETURN_IF_ERROR(ReadElement(source, header.elements[e],
                                static_cast<int>(e) == header.vertex_element, vertices, soup));
  }
  return soup;
}

}  // namespace

absl::StatusOr<PolygonSoup> ReadPly(absl::string_view bytes) {
  RETURN_IF_ERROR(RejectCompressed(bytes, "PLY"));
  ASSIGN_OR_RETURN(const Header header, ReadHeader(bytes));
  const absl::string_view data = bytes.substr(header.data_offset);
  RETURN_IF_ERROR(CheckCountsAgainstData(header, data.size()));
  if (header.encoding == Encoding::kAscii) {
    AsciiSource source(data, header.data_line);
    ASSIGN_OR_RETURN(PolygonSoup soup, ReadRecords(source, header));
    RETURN_IF_ERROR(source.CheckNothingAfterRecords());
    return soup;
  }
  BinarySource source(bytes, header.data_offset, header.encoding == Encoding::kBinaryBigEndian);
  return ReadRecords(source, header);
}

}  // namespace graspd
