#include "core/mesh/gltf/gltf_checks.h"

#include <algorithm>
#include <cstddef>
#include <exception>
#include <initializer_list>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "nlohmann/json.hpp"

namespace graspd {
namespace {

using Json = nlohmann::json;

uint32_t LittleEndian32(absl::string_view bytes, size_t at) {
  uint32_t v = 0;
  for (int b = 3; b >= 0; --b) v = (v << 8) | static_cast<unsigned char>(bytes[at + b]);
  return v;
}

// The JSON of a glTF, or of a GLB's first chunk: at byte 20 in both GLB versions, its length
// at byte 12. Exporters pad the chunk with spaces or NULs, which assimp's parser stops at.
absl::string_view JsonText(absl::string_view bytes, bool* binary) {
  *binary = absl::StartsWith(bytes, "glTF");
  if (!*binary) return bytes;
  if (bytes.size() < 20) return {};
  absl::string_view json = bytes.substr(20, LittleEndian32(bytes, 12));
  while (!json.empty() && (json.back() == '\0' || absl::ascii_isspace(json.back()))) {
    json.remove_suffix(1);
  }
  return json;
}

// A GLB's chunk lengths against the bytes there are: assimp 5.2 allocates what the header
// declares before reading it (a JSON chunk declared 2 GB long: mesh_upload_fuzzer). Version 2:
// the JSON chunk's length at byte 12, and a BIN chunk's after it if the file's declared length
// makes assimp read one; version 1: the scene's length at byte 12, and the body is the declared
// file length minus the scene. The declared file length alone is not checked in version 2
// (assimp does not allocate by it, and exporters have written it wrong).
absl::Status CheckGlbChunks(absl::string_view bytes) {
  if (bytes.size() < 20) {
    return absl::InvalidArgumentError(
        absl::StrCat("the GLB is ", bytes.size(),
                     " bytes long, shorter than its 20-byte header; upload the whole file"));
  }
  const uint32_t version = LittleEndian32(bytes, 4);
  const uint64_t declared = LittleEndian32(bytes, 8);
  const uint64_t json_length = LittleEndian32(bytes, 12);
  const auto too_long = [&](absl::string_view what, size_t at, uint64_t length, uint64_t left) {
    return absl::InvalidArgumentError(absl::StrCat(
        "the GLB's ", what, " (header at byte ", at, ") declares ", length, " bytes, but only ",
        left, " follow it; upload the whole file or re-export it"));
  };
  const uint64_t left = bytes.size() - 20;
  if (json_length > left)
    return too_long(version == 1 ? "scene" : "JSON chunk", 12, json_length, left);
  if (version == 1) {
    const uint64_t body = (20 + json_length + 3) / 4 * 4;  // assimp rounds it up to 4
    if (declared > bytes.size() || declared < body) {
      return absl::InvalidArgumentError(
          absl::StrCat("the GLB (version 1) declares a length of ", declared,
                       " bytes, but the file has ", bytes.size(), " and its scene ends at byte ",
                       body, "; upload the whole file or re-export it"));
    }
    return absl::OkStatus();
  }
  const uint64_t bin_header = 20 + json_length;
  if (declared >= bin_header + 8 && bytes.size() >= bin_header + 8) {
    const uint64_t bin_length = LittleEndian32(bytes, bin_header);
    const uint64_t bin_left = bytes.size() - bin_header - 8;
    if (bin_length > bin_left) return too_long("BIN chunk", bin_header, bin_length, bin_left);
  }
  return absl::OkStatus();
}

// Before parsing: assimp's parser recurses once per level, and so would destroying a DOM.
absl::Status CheckDepth(absl::string_view json) {
  int depth = 0;
  for (size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (c == '"') {  // skip the string, escapes included
      for (++i; i < json.size() && json[i] != '"'; ++i) i += json[i] == '\\' ? 1 : 0;
    } else if (c == '{' || c == '[') {
      if (++depth > kMaxGltfJsonDepth) {
        return absl::InvalidArgumentError(
            absl::StrCat("the glTF JSON nests objects and arrays more than ", kMaxGltfJsonDepth,
                         " deep (at byte ", i, "); no glTF needs that: re-export the file"));
      }
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
  return absl::OkStatus();
}

// Parses `json`, refusing duplicate keys: nlohmann keeps the last of them and assimp's
// rapidjson the first, so a duplicate would let the document we check differ from the one
// assimp reads.
absl::StatusOr<Json> Parse(absl::string_view json, bool binary) {
  const char* what = binary ? "the GLB's JSON chunk" : "the glTF";
  std::vector<std::unordered_set<std::string>> keys;
  std::string duplicate;
  const Json::parser_callback_t on_event = [&](int, Json::parse_event_t event, Json& parsed) {
    if (event == Json::parse_event_t::object_start) keys.emplace_back();
    if (event == Json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    if (event == Json::parse_event_t::key && !keys.empty() && parsed.is_string() &&
        !keys.back().insert(parsed.get<std::string>()).second && duplicate.empty()) {
      duplicate = parsed.get<std::string>();
    }
    return true;
  };
  Json doc;
  try {
    doc = Json::parse(json.begin(), json.end(), on_event);
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(
        what, " is not valid JSON (", absl::string_view(e.what()).substr(0, 200),
        "); upload the whole file, re-export it, or give its real format if it is not glTF"));
  }
  if (!duplicate.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, " has the key \"", duplicate.substr(0, 40),
                     "\" twice in one object; JSON readers disagree on which one counts, so "
                     "graspd reads neither: re-export the file"));
  }
  if (!doc.is_object()) {
    return absl::InvalidArgumentError(absl::StrCat(what, " is not a JSON object"));
  }
  return doc;
}

// A glTF collection: an array in version 2 (ids are indices), an object in version 1 (ids are
// keys). Entries in document order.
std::vector<std::pair<std::string, const Json*>> Items(const Json& doc, const char* name) {
  std::vector<std::pair<std::string, const Json*>> out;
  const auto it = doc.find(name);
  if (it == doc.end()) return out;
  if (it->is_array()) {
    for (size_t i = 0; i < it->size(); ++i) out.emplace_back(std::to_string(i), &(*it)[i]);
  } else if (it->is_object()) {
    for (const auto& [key, value] : it->items()) out.emplace_back(key, &value);
  }
  return out;
}

// A reference to an entry of a collection (an index or an id); nullopt if it is neither, which
// assimp reports itself.
std::optional<std::string> Ref(const Json& v) {
  if (v.is_number_unsigned()) return std::to_string(v.get<uint64_t>());
  if (v.is_string()) return v.get<std::string>();
  return std::nullopt;
}

// Calls fn(mesh_id, index, primitive) for every primitive of every mesh in document order (a
// primitive that is not an object too: the caller decides), until fn returns an error.
template <typename Fn>
absl::Status ForEachPrimitive(const Json& doc, Fn&& fn) {
  for (const auto& [mesh_id, mesh] : Items(doc, "meshes")) {
    if (!mesh->is_object()) continue;
    const auto primitives = mesh->find("primitives");
    if (primitives == mesh->end() || !primitives->is_array()) continue;
    for (size_t p = 0; p < primitives->size(); ++p) {
      if (absl::Status s = fn(mesh_id, p, (*primitives)[p]); !s.ok()) return s;
    }
  }
  return absl::OkStatus();
}

// The accessors by id, and the count of those that give one.
struct AccessorIndex {
  explicit AccessorIndex(const Json& doc) {
    for (const auto& [id, accessor] : Items(doc, "accessors")) {
      by_id[id] = accessor;
      if (!accessor->is_object()) continue;
      const auto c = accessor->find("count");
      if (c != accessor->end() && c->is_number_unsigned()) count[id] = c->get<uint64_t>();
    }
  }
  uint64_t CountOf(const std::string& id) const {
    const auto it = count.find(id);
    return it == count.end() ? uint64_t{0} : it->second;
  }
  std::unordered_map<std::string, const Json*> by_id;
  std::unordered_map<std::string, uint64_t> count;
};

// The node graph must be disjoint trees: assimp builds a node once per path to it.
absl::Status CheckNodeTrees(const Json& doc) {
  const auto nodes = Items(doc, "nodes");
  std::unordered_map<std::string, size_t> index;
  for (size_t i = 0; i < nodes.size(); ++i) index.emplace(nodes[i].first, i);
  const auto error = [](const std::string& what) {
    return absl::InvalidArgumentError(absl::StrCat(
        "the glTF's ", what,
        "; glTF nodes form disjoint trees (every node has at most one parent, none is its own "
        "ancestor, a scene lists its roots once): fix the file or re-export it"));
  };
  const auto name = [&](size_t i) { return absl::StrCat("node ", nodes[i].first.substr(0, 40)); };
  std::vector<std::optional<size_t>> parent(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (!nodes[i].second->is_object()) continue;
    const auto children = nodes[i].second->find("children");
    if (children == nodes[i].second->end() || !children->is_array()) continue;
    for (const Json& child : *children) {
      const std::optional<std::string> ref = Ref(child);
      const auto c = ref ? index.find(*ref) : index.end();
      if (c == index.end()) continue;  // a missing node: assimp refuses the file
      if (c->second == i) return error(absl::StrCat(name(i), " is its own child"));
      if (parent[c->second] == i) {
        return error(
            absl::StrCat(name(c->second), " is listed twice among the children of ", name(i)));
      }
      if (parent[c->second]) {
        return error(absl::StrCat(name(c->second), " is a child of both ", name(*parent[c->second]),
                                  " and ", name(i)));
      }
      parent[c->second] = i;
    }
  }
  // With at most one parent each, the graph is a forest unless walking up meets the walk.
  std::vector<char> state(nodes.size(), 0);  // 0 unseen, 1 on the current walk, 2 done
  for (size_t i = 0; i < nodes.size(); ++i) {
    std::vector<size_t> walk;
    std::optional<size_t> j = i;
    while (j && state[*j] == 0) {
      state[*j] = 1;
      walk.push_back(*j);
      j = parent[*j];
    }
    if (j && state[*j] == 1) return error(absl::StrCat(name(*j), " is its own ancestor"));
    for (size_t k : walk) state[k] = 2;
  }
  for (const auto& [scene_id, scene] : Items(doc, "scenes")) {
    if (!scene->is_object()) continue;
    const auto roots = scene->find("nodes");
    if (roots == scene->end() || !roots->is_array()) continue;
    std::unordered_set<size_t> seen;
    for (const Json& root : *roots) {
      const std::optional<std::string> ref = Ref(root);
      const auto r = ref ? index.find(*ref) : index.end();
      if (r == index.end()) continue;
      if (!seen.insert(r->second).second) {
        return error(
            absl::StrCat("scene ", scene_id.substr(0, 40), " lists ", name(r->second), " twice"));
      }
      if (parent[r->second]) {
        return error(absl::StrCat("scene ", scene_id.substr(0, 40), " lists ", name(r->second),
                                  " as a root, but it is a child of ", name(*parent[r->second])));
      }
    }
  }
  return absl::OkStatus();
}

// A primitive as its JSON describes it: its accessors, its mode and how many corners (indices,
// or vertices without indices) it draws. Shared by the checks and by PrimitiveFaces, so both
// read a primitive the same way.
struct PrimitiveShape {
  GltfPrimitiveFaces faces;
  uint64_t mode = 4;  // TRIANGLES, the default; a mode that is no unsigned number reads as it
  uint64_t corners = 0;
};

PrimitiveShape ShapeOf(const std::string& mesh_id, size_t p, const Json& primitive,
                       const AccessorIndex& accessors) {
  PrimitiveShape shape{.faces = {.mesh = mesh_id, .primitive = p}};
  GltfPrimitiveFaces& faces = shape.faces;
  if (!primitive.is_object()) return shape;
  if (const auto i = primitive.find("indices"); i != primitive.end()) {
    faces.indices_accessor = Ref(*i).value_or("");
  }
  if (const auto a = primitive.find("attributes"); a != primitive.end() && a->is_object()) {
    if (const auto pos = a->find("POSITION"); pos != a->end()) {
      faces.position_accessor = Ref(*pos).value_or("");
    }
  }
  if (const auto m = primitive.find("mode"); m != primitive.end() && m->is_number_unsigned()) {
    shape.mode = m->get<uint64_t>();
  }
  faces.vertices = accessors.CountOf(faces.position_accessor);
  shape.corners =
      faces.indices_accessor.empty() ? faces.vertices : accessors.CountOf(faces.indices_accessor);
  faces.triangle_mode = shape.mode >= 4 && shape.mode <= 6;
  if (shape.mode == 4) faces.triangles = shape.corners / 3;
  if (shape.mode == 5 || shape.mode == 6) {
    faces.triangles = shape.corners >= 3 ? shape.corners - 2 : 0;
  }
  return shape;
}

// What assimp 5.2 reads of a primitive without checking it, refused here:
// - the indices of point and line primitives (modes 0 to 3) against the vertex count: an index
//   past it crashed the reader (mesh_upload_fuzzer). Only triangles make contacts, so such a
//   primitive is refused rather than read; without indices it is harmless and left out;
// - the accessors' types: a POSITION accessor of SCALAR integers (and an indices accessor of
//   VEC3 floats) leaked inside assimp. The glTF specification allows only VEC3 FLOAT positions
//   and SCALAR unsigned-integer indices.
absl::Status CheckPrimitives(const Json& doc, const AccessorIndex& accessors) {
  static constexpr const char* kModeNames[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
  // "" if accessor `id` is `type` with one of `components`, else what it is instead.
  const auto mismatch = [&](const std::string& id, absl::string_view type,
                            std::initializer_list<uint64_t> components) -> std::string {
    const auto it = accessors.by_id.find(id);
    if (it == accessors.by_id.end() || !it->second->is_object()) return "missing";
    const Json& a = *it->second;
    const auto t = a.find("type");
    const auto c = a.find("componentType");
    const std::string have_type = t != a.end() && t->is_string() ? t->get<std::string>() : "";
    const uint64_t have_component =
        c != a.end() && c->is_number_unsigned() ? c->get<uint64_t>() : 0;
    if (have_type == type &&
        std::find(components.begin(), components.end(), have_component) != components.end()) {
      return "";
    }
    return absl::StrCat(have_type.empty() ? "of no type" : have_type, " with componentType ",
                        have_component);
  };
  return ForEachPrimitive(
      doc, [&](const std::string& mesh_id, size_t p, const Json& primitive) -> absl::Status {
        if (!primitive.is_object()) return absl::OkStatus();
        const std::string where = absl::StrCat("glTF mesh ", mesh_id, " primitive ", p);
        const PrimitiveShape shape = ShapeOf(mesh_id, p, primitive, accessors);
        const std::string& position_id = shape.faces.position_accessor;  // empty without one
        const std::string& indices_id = shape.faces.indices_accessor;
        const uint64_t mode = shape.mode;
        const bool has_indices = primitive.contains("indices");
        if (has_indices && mode <= 3) {
          return absl::InvalidArgumentError(absl::StrCat(
              where, " draws indexed ", kModeNames[mode], " (mode ", mode,
              "): graspd plans on triangles only (modes 4, 5 and 6) and does not read indexed "
              "point or line primitives; remove them from the file (or export triangles only)"));
        }
        if (const auto a = primitive.find("attributes");
            a != primitive.end() && a->is_object() && a->contains("POSITION")) {
          if (const std::string bad = mismatch(position_id, "VEC3", {5126}); !bad.empty()) {
            return absl::InvalidArgumentError(
                absl::StrCat(where, ": its POSITION accessor ", position_id, " is ", bad,
                             "; positions must be VEC3 of FLOAT (componentType 5126)"));
          }
        }
        if (has_indices) {
          if (const std::string bad = mismatch(indices_id, "SCALAR", {5121, 5123, 5125});
              !bad.empty()) {
            return absl::InvalidArgumentError(absl::StrCat(
                where, ": its indices accessor ", indices_id, " is ", bad,
                "; indices must be SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT "
                "(componentType 5121, 5123 or 5125)"));
          }
        }
        // assimp 5.2 counts a strip's or fan's faces as corners - 2 (a line strip's as
        // corners - 1) in unsigned arithmetic: with fewer corners it allocated 2^32 - 1 faces
        // (64 GB; mesh_upload_fuzzer, a LINE_STRIP without positions).
        if (mode == 3 || mode == 5 || mode == 6) {
          const uint64_t corners = shape.corners;
          const uint64_t needed = mode == 3 ? 1 : 3;
          if (corners < needed) {
            return absl::InvalidArgumentError(absl::StrCat(
                where, " is a ",
                mode == 3   ? "LINE_STRIP"
                : mode == 5 ? "TRIANGLE_STRIP"
                            : "TRIANGLE_FAN",
                " (mode ", mode, ") of ", corners, indices_id.empty() ? " vertices" : " indices",
                position_id.empty() && indices_id.empty() ? " (it has no POSITION attribute)" : "",
                "; it needs at least ", needed,
                ": remove the primitive, or fix its accessor's count"));
          }
        }
        return absl::OkStatus();
      });
}

// Sparse accessors are refused, and the elements of the accessors the primitives name (each
// time they are named: assimp copies them per primitive) must fit the budget of max_faces.
absl::Status CheckAccessors(const Json& doc, const AccessorIndex& accessors, int64_t max_faces) {
  for (const auto& [id, accessor] : Items(doc, "accessors")) {  // the first in document order
    if (accessor->is_object() && accessor->contains("sparse")) {
      return absl::InvalidArgumentError(absl::StrCat(
          "the glTF's accessor ", id.substr(0, 40),
          " is sparse, which graspd does not read (assimp 5.2 mishandles sparse accessors); "
          "re-export the mesh without them (exporters write plain accessors by default)"));
    }
  }
  double elements = 0;
  const auto add = [&](const Json& ref) {
    const std::optional<std::string> id = Ref(ref);
    if (id) elements += static_cast<double>(accessors.CountOf(*id));
  };
  const auto add_all = [&](const Json& attributes) {
    if (!attributes.is_object()) return;
    for (const auto& [semantic, ref] : attributes.items()) add(ref);
  };
  size_t num_primitives = 0;
  absl::Status walked =
      ForEachPrimitive(doc, [&](const std::string&, size_t, const Json& primitive) {
        if (++num_primitives > kMaxGltfPrimitives) {
          return absl::ResourceExhaustedError(absl::StrCat(
              "the glTF has more than ", kMaxGltfPrimitives,
              " primitives (each becomes a mesh of its own while loading); merge them into "
              "fewer primitives, or send the mesh as OBJ, PLY, STL or OFF"));
        }
        if (!primitive.is_object()) return absl::OkStatus();
        if (const auto i = primitive.find("indices"); i != primitive.end()) add(*i);
        if (const auto a = primitive.find("attributes"); a != primitive.end()) add_all(*a);
        if (const auto t = primitive.find("targets"); t != primitive.end() && t->is_array()) {
          for (const Json& target : *t) add_all(target);
        }
        return absl::OkStatus();
      });
  if (!walked.ok()) return walked;
  // Indices (3 per face) and a few attributes of up to 3 vertices per face, with room to spare.
  const double budget = 16.0 * static_cast<double>(std::max<int64_t>(max_faces, 0)) + 1e6;
  if (elements > budget) {
    // Printed as whole numbers without a cast: declared counts go up to 2^64, past int64.
    return absl::ResourceExhaustedError(absl::StrCat(
        "the glTF's primitives name accessors of ", absl::StrFormat("%.0f", elements),
        " elements in all (an accessor counts once per primitive naming it: it is copied for "
        "each), more than the ",
        absl::StrFormat("%.0f", budget), " a mesh of at most ", max_faces,
        " triangles needs; send a smaller mesh, or ask the operator to raise --max_faces"));
  }
  // Every accessor once, the ones no primitive names too (skins' and animations'): assimp 5.2
  // allocates an accessor's elements before it checks them against its buffer view.
  double declared = 0;
  for (const auto& entry : accessors.count) declared += static_cast<double>(entry.second);
  if (declared > budget) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "the glTF's accessors declare ", absl::StrFormat("%.0f", declared),
        " elements in all, more than the ", absl::StrFormat("%.0f", budget), " a mesh of at most ",
        max_faces,
        " triangles needs; send a smaller mesh (without animations), or ask the operator to "
        "raise --max_faces"));
  }
  return absl::OkStatus();
}

// A glTF 2 document (asset.version "2.x"); version 1 names its collections by key.
bool IsVersion2(const Json& doc) {
  const auto asset = doc.find("asset");
  if (asset == doc.end() || !asset->is_object()) return false;
  const auto version = asset->find("version");
  return version != asset->end() && version->is_string() &&
         absl::StartsWith(version->get<std::string>(), "2");
}

// Every primitive in document order, with the triangles its JSON says it has.
std::vector<GltfPrimitiveFaces> PrimitiveFaces(const Json& doc, const AccessorIndex& accessors) {
  std::vector<GltfPrimitiveFaces> out;
  ForEachPrimitive(doc, [&](const std::string& mesh_id, size_t p, const Json& primitive) {
    out.push_back(ShapeOf(mesh_id, p, primitive, accessors).faces);
    return absl::OkStatus();
  }).IgnoreError();
  return out;
}

}  // namespace

absl::Status CheckGltfStructure(absl::string_view bytes, int64_t max_faces,
                                std::vector<GltfPrimitiveFaces>* primitives) {
  bool binary = false;
  const absl::string_view json = JsonText(bytes, &binary);
  if (binary) {
    if (absl::Status s = CheckGlbChunks(bytes); !s.ok()) return s;
  }
  if (absl::Status s = CheckDepth(json); !s.ok()) return s;
  absl::StatusOr<Json> doc = Parse(json, binary);
  if (!doc.ok()) return doc.status();
  if (absl::Status s = CheckNodeTrees(*doc); !s.ok()) return s;
  const AccessorIndex accessors(*doc);
  if (absl::Status s = CheckAccessors(*doc, accessors, max_faces); !s.ok()) return s;
  if (absl::Status s = CheckPrimitives(*doc, accessors); !s.ok()) return s;
  if (primitives != nullptr) {
    primitives->clear();
    if (IsVersion2(*doc)) *primitives = PrimitiveFaces(*doc, accessors);
  }
  return absl::OkStatus();
}

}  // namespace graspd
