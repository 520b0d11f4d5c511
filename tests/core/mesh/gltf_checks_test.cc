// The glTF structure checks (core/mesh/gltf/gltf_checks.h) on small hand-written documents, and
// the bombs they exist for through the whole loader.
#include "core/mesh/gltf/gltf_checks.h"

#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "core/mesh/mesh_loader.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace graspd {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// A one-triangle glTF 2 document with its buffer as a data URI (positions 0,0,0 1,0,0 0,1,0
// and indices 0 1 2); `nodes` and `meshes` replace the defaults when given.
std::string Gltf(const std::string& nodes = R"([{"mesh": 0}])",
                 const std::string& scenes = R"([{"nodes": [0]}])",
                 const std::string& meshes =
                     R"([{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}])",
                 const std::string& accessor_extra = "") {
  return absl::StrCat(
      R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": )", scenes, R"(, "nodes": )", nodes,
      R"(, "meshes": )", meshes,
      R"(, "buffers": [{"byteLength": 42, "uri": "data:application/octet-stream;base64,)",
      "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIA", R"("}],)",
      R"( "bufferViews": [{"buffer": 0, "byteLength": 36}, )",
      R"({"buffer": 0, "byteOffset": 36, "byteLength": 6}],)",
      R"( "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",)",
      R"( "min": [0, 0, 0], "max": [1, 1, 0])", accessor_extra, R"(},)",
      R"( {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]})");
}

absl::Status Check(const std::string& json, int64_t max_faces = 1000) {
  return CheckGltfStructure(json, max_faces);
}

TEST(GltfChecksTest, AWellFormedDocumentPassesAndLoads) {
  EXPECT_TRUE(Check(Gltf()).ok()) << Check(Gltf());
  const auto loaded = LoadMeshFromBytes(Gltf(), {.format = MeshFormat::kGltf});
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->mesh.num_faces(), 1);
  // Trees of nodes, instancing a mesh more than once, are fine.
  const std::string tree = R"([{"children": [1, 2]}, {"mesh": 0}, {"mesh": 0, "children": [3]},
                               {"mesh": 0, "translation": [0, 0, 1]}])";
  EXPECT_TRUE(Check(Gltf(tree)).ok()) << Check(Gltf(tree));
}

// Shared children: assimp builds a node once per path to it, so 30 nodes each naming the next
// twice are 2^30 nodes (more than 4 GB from a 1.3 KB upload).
TEST(GltfChecksTest, NodesMustFormDisjointTrees) {
  struct Case {
    std::string nodes, scenes, message;
  };
  for (const Case& c : {
           Case{R"([{"children": [2]}, {"children": [2]}, {"mesh": 0}])", R"([{"nodes": [0, 1]}])",
                "node 2 is a child of both node 0 and node 1"},
           Case{R"([{"children": [1, 1]}, {"mesh": 0}])", R"([{"nodes": [0]}])",
                "node 1 is listed twice among the children of node 0"},
           Case{R"([{"mesh": 0, "children": [0]}])", R"([{"nodes": [0]}])",
                "node 0 is its own child"},
           Case{R"([{"mesh": 0, "children": [1]}, {"children": [0]}])", R"([{"nodes": []}])",
                "is its own ancestor"},
           Case{R"([{"mesh": 0}])", R"([{"nodes": [0, 0]}])", "scene 0 lists node 0 twice"},
           Case{R"([{"children": [1]}, {"mesh": 0}])", R"([{"nodes": [0, 1]}])",
                "scene 0 lists node 1 as a root, but it is a child of node 0"},
       }) {
    const absl::Status s = Check(Gltf(c.nodes, c.scenes));
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.nodes;
    EXPECT_THAT(s.message(), AllOf(HasSubstr(c.message), HasSubstr("disjoint trees"))) << c.nodes;
  }
  // The bomb itself, through the loader: refused at once instead of exhausting memory.
  std::string chain = "[";
  for (int i = 0; i < 30; ++i)
    absl::StrAppend(&chain, R"({"children": [)", i + 1, ",", i + 1, "]},");
  absl::StrAppend(&chain, R"({"mesh": 0}])");
  const auto loaded = LoadMeshFromBytes(Gltf(chain), {.format = MeshFormat::kAuto});
  EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(loaded.status().message(), HasSubstr("listed twice among the children"));
}

// glTF 1.0 keeps its collections in objects and refers to entries by id.
TEST(GltfChecksTest, VersionOneIdsAreCheckedToo) {
  const std::string v1 = R"({"asset": {"version": "1.0"}, "scene": "s", "scenes": {"s": {"nodes":
      ["a", "b"]}}, "nodes": {"a": {"children": ["c"]}, "b": {"children": ["c"]}, "c": {}}})";
  EXPECT_THAT(Check(v1).message(), HasSubstr("node c is a child of both node a and node b"));
  std::string tree = v1;
  absl::StrReplaceAll({{R"("b": {"children": ["c"]})", R"("b": {})"}}, &tree);
  EXPECT_TRUE(Check(tree).ok()) << Check(tree);
}

TEST(GltfChecksTest, SparseAccessorsAreRefused) {
  const std::string sparse =
      Gltf(R"([{"mesh": 0}])", R"([{"nodes": [0]}])",
           R"([{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}])",
           R"(, "sparse": {"count": 2000000000, "indices": {"bufferView": 1, "componentType": 5123},
         "values": {"bufferView": 0}})");
  const absl::Status s = Check(sparse);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("accessor 0 is sparse"));
}

// assimp copies an accessor into every primitive naming it: 2,000 primitives naming the same
// accessors are 2,000 copies, from 70 bytes of JSON each.
TEST(GltfChecksTest, AccessorsCopiedPerPrimitiveMustFitTheFaceBudget) {
  std::string primitives = "[{\"primitives\": [";
  for (int i = 0; i < 2000; ++i) {
    absl::StrAppend(&primitives, i ? "," : "",
                    R"({"attributes": {"POSITION": 0, "NORMAL": 0}, "indices": 1})");
  }
  absl::StrAppend(&primitives, "]}]");
  std::string many = Gltf(R"([{"mesh": 0}])", R"([{"nodes": [0]}])", primitives);
  // Declared counts are what assimp sizes its copies by (before it finds the buffer short).
  absl::StrReplaceAll({{R"("count": 3, "type": "VEC3")", R"("count": 600, "type": "VEC3")"}},
                      &many);
  // 2,000 x (600 + 600 + 3) = 2,406,000 elements: more than 16 x 1,000 + 1e6, fewer than
  // 16 x 100,000 + 1e6.
  const absl::Status s = Check(many, 1000);
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted) << s;
  EXPECT_THAT(s.message(),
              AllOf(HasSubstr("2406000 elements"), HasSubstr("1016000"), HasSubstr("--max_faces")));
  EXPECT_TRUE(Check(many, 100'000).ok());
}

// A declared count past int64 (10^19 fits uint64) is refused with the number as written; it
// was cast to int64 for the message (undefined behaviour, found by mesh_upload_fuzzer).
// assimp 5.2 allocates an accessor's elements before checking them against its buffer view,
// also for accessors no primitive names (a skin's inverse bind matrices, an animation's
// keys): every accessor counts once against the same budget.
TEST(GltfChecksTest, AccessorsNoPrimitiveNamesCountToo) {
  const std::string doc =
      Gltf(R"([{"mesh": 0}])", R"([{"nodes": [0]}])",
           R"([{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}])");
  EXPECT_TRUE(Check(doc).ok());
  std::string skinned = doc;
  const std::string last = R"("type": "SCALAR"}]})";
  ASSERT_TRUE(absl::EndsWith(skinned, last));
  skinned.resize(skinned.size() - 2);
  skinned += R"(, {"bufferView": 0, "componentType": 5126, "count": 900000000, "type": "MAT4"}]})";
  const absl::Status s = Check(skinned);
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(s.message(), HasSubstr("the glTF's accessors declare 900000006 elements in all"));
}

TEST(GltfChecksTest, ACountPastInt64IsRefusedWithItsValue) {
  std::string huge = Gltf(R"([{"mesh": 0}])", R"([{"nodes": [0]}])",
                          R"([{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}])");
  absl::StrReplaceAll(
      {{R"("count": 3, "type": "VEC3")", R"("count": 10000000000000000000, "type": "VEC3")"}},
      &huge);
  const absl::Status s = Check(huge, 1000);
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted) << s;
  EXPECT_THAT(s.message(), AllOf(HasSubstr("10000000000000000000"), HasSubstr("1016000")));
}

TEST(GltfChecksTest, PrimitivesAreCapped) {
  const auto with_primitives = [](size_t n) {
    std::string primitives = "[{\"primitives\": [";
    for (size_t i = 0; i < n; ++i) absl::StrAppend(&primitives, i ? "," : "", "{}");
    return Gltf(R"([{"mesh": 0}])", R"([{"nodes": [0]}])", absl::StrCat(primitives, "]}]"));
  };
  EXPECT_TRUE(Check(with_primitives(kMaxGltfPrimitives)).ok());
  const absl::Status s = Check(with_primitives(kMaxGltfPrimitives + 1));
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted) << s;
  EXPECT_THAT(s.message(), HasSubstr("more than 65536 primitives"));
}

TEST(GltfChecksTest, DuplicateKeysAreRefused) {
  // nlohmann keeps the last key, assimp's rapidjson the first: a decoy after the real nodes.
  std::string doubled = Gltf(R"([{"children": [1, 1]}, {"mesh": 0}])");
  doubled.insert(doubled.size() - 1, R"(, "nodes": [{"mesh": 0}])");
  const absl::Status s = Check(doubled);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("has the key \"nodes\" twice in one object"));
  // The same key in different objects is normal.
  EXPECT_TRUE(Check(Gltf(R"([{"mesh": 0, "name": "a"}, {"name": "b"}])")).ok());
}

TEST(GltfChecksTest, NotJsonAndTooDeepAreRefusedWithWhere) {
  const absl::Status cut = Check(Gltf().substr(0, 80));
  EXPECT_EQ(cut.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(cut.message(), AllOf(HasSubstr("the glTF is not valid JSON"), HasSubstr("parse")));
  const std::string deep = absl::StrCat(R"({"asset": {"version": "2.0"}, "extras": )",
                                        std::string(65, '['), std::string(65, ']'), "}");
  // The outer object is level 1, so the 64th '[' is level 65.
  EXPECT_THAT(Check(deep).message(),
              HasSubstr(absl::StrCat("more than 64 deep (at byte ", deep.find('[') + 63, ")")));
  // Brackets inside strings are text, not nesting.
  const std::string text = absl::StrCat(R"({"asset": {"version": "2.0", "generator": ")",
                                        std::string(100, '['), R"(\"]"}})");
  EXPECT_TRUE(Check(text).ok()) << Check(text);
}

TEST(GltfChecksTest, GlbJsonChunkIsCheckedAndItsPaddingIgnored) {
  const auto glb = [](std::string json, char pad) {
    while (json.size() % 4 != 0) json.push_back(pad);
    std::string out = "glTF";
    for (uint32_t v : {uint32_t{2}, static_cast<uint32_t>(20 + json.size()),
                       static_cast<uint32_t>(json.size())}) {
      for (int b = 0; b < 4; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
    }
    return absl::StrCat(out, "JSON", json);
  };
  for (char pad : {' ', '\0'}) {
    EXPECT_TRUE(Check(glb(Gltf() + " ", pad)).ok()) << Check(glb(Gltf() + " ", pad));
    const absl::Status s = Check(glb(Gltf(R"([{"mesh": 0, "children": [0]}])") + " ", pad));
    EXPECT_THAT(s.message(), HasSubstr("node 0 is its own child"));
  }
  EXPECT_THAT(Check(glb("{\"asset\": ", ' ')).message(),
              HasSubstr("the GLB's JSON chunk is not valid JSON"));
}

// assimp 5.2 allocates a GLB chunk as long as its header declares before reading it (a JSON
// chunk declared 2 GB long: a mesh_upload_fuzzer finding, now a corpus seed). A chunk longer
// than the bytes after it is refused, naming it and both lengths.
TEST(GltfChecksTest, GlbChunksLongerThanTheFileAreRefusedNamingThem) {
  const auto u32 = [](uint32_t v) {
    std::string out;
    for (int b = 0; b < 4; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
    return out;
  };
  const std::string json = R"({"asset": {"version": "2.0"}})";
  const auto glb = [&](uint32_t version, uint32_t declared, uint32_t json_length,
                       const std::string& rest) {
    return absl::StrCat("glTF", u32(version), u32(declared), u32(json_length), "JSON", json, rest);
  };
  const uint32_t n = static_cast<uint32_t>(json.size());
  EXPECT_TRUE(Check(glb(2, 20 + n, n, "")).ok());
  EXPECT_THAT(Check(glb(2, 20 + n, 0x800001d8u, "")).message(),
              HasSubstr(absl::StrCat("the GLB's JSON chunk (header at byte 12) declares ",
                                     0x800001d8u, " bytes, but only ", n, " follow it")));
  const std::string bin_header = absl::StrCat(u32(0x7fffffffu), "BIN", std::string(1, '\0'));
  EXPECT_THAT(Check(glb(2, 0x7fffffffu, n, bin_header + "abcd")).message(),
              HasSubstr(absl::StrCat("the GLB's BIN chunk (header at byte ", 20 + n,
                                     ") declares 2147483647 bytes, but only 4 follow it")));
  EXPECT_THAT(Check(glb(1, 0x7fffffffu, n, "")).message(),
              HasSubstr("the GLB (version 1) declares a length of 2147483647 bytes"));
}

// tests/fuzz/mesh_upload_fuzzer: assimp 5.2 leaked the decoded buffer of a data URI whose media
// type was not octet-stream; such a URI is refused before assimp sees it.
TEST(GltfChecksTest, ADataUriOfAnotherMediaTypeIsRefusedNamingIt) {
  std::string odd = Gltf();
  const size_t at = odd.find("application/octet-stream");
  ASSERT_NE(at, std::string::npos);
  odd.replace(at, 24, "application/oc------tet-stream");
  const auto loaded = LoadMeshFromBytes(odd, {.format = MeshFormat::kGltf});
  EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(loaded.status().message(),
              HasSubstr("has the media type \"application/oc------tet-stream\", not one that"));
  std::string buffer_type = Gltf();
  buffer_type.replace(at, 24, "application/gltf-buffer");
  EXPECT_TRUE(LoadMeshFromBytes(buffer_type, {.format = MeshFormat::kGltf}).ok());
}

// A glTF 2 square of two triangles (vertices 0..3, indices 0 1 2 and 0 2 `last`), one
// primitive in the given mode, its buffer built here.
std::string Square(uint16_t last, int mode = 4) {
  std::string buffer;
  const auto append = [&buffer](const auto& value) {
    buffer.append(reinterpret_cast<const char*>(&value), sizeof(value));
  };
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.f}) append(v);
  for (uint16_t i : {uint16_t{0}, uint16_t{1}, uint16_t{2}, uint16_t{0}, uint16_t{2}, last}) {
    append(i);
  }
  return absl::StrCat(
      R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],)",
      R"( "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0},)",
      R"( "indices": 1, "mode": )", mode, R"(}]}], "buffers": [{"byteLength": )", buffer.size(),
      R"(, "uri": "data:application/octet-stream;base64,)", absl::Base64Escape(buffer),
      R"("}], "bufferViews": [{"buffer": 0, "byteLength": 48},)",
      R"( {"buffer": 0, "byteOffset": 48, "byteLength": 12}],)",
      R"( "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",)",
      R"( "min": [0, 0, 0], "max": [1, 1, 0]},)",
      R"( {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}]})");
}

// Issue 15: assimp 5.2 drops a triangle whose index is past the vertex count, and the mesh had
// one face less than the file; the loader refuses the file and names the accessors.
TEST(GltfChecksTest, AnIndexPastTheVertexCountIsAnErrorNamingTheAccessors) {
  const auto square = LoadMeshFromBytes(Square(3), {.format = MeshFormat::kGltf});
  ASSERT_TRUE(square.ok()) << square.status();
  EXPECT_EQ(square->mesh.num_faces(), 2);
  for (uint16_t bad : {uint16_t{4}, uint16_t{7}, uint16_t{65535}}) {
    const auto loaded = LoadMeshFromBytes(Square(bad), {.format = MeshFormat::kGltf});
    ASSERT_FALSE(loaded.ok()) << bad << ": " << loaded->mesh.num_faces() << " faces";
    EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(loaded.status().message(),
                AllOf(HasSubstr("glTF mesh 0 primitive 0: the indices accessor 1 refers to a "
                                "vertex past the 4 of the POSITION accessor 0 (1 of its 2 "
                                "triangles)"),
                      HasSubstr("fix the index accessor")))
        << bad;
  }
  // Detected from the bytes too, and the same in the other triangle mode with indices.
  EXPECT_THAT(LoadMeshFromBytes(Square(9)).status().message(),
              HasSubstr("the indices accessor 1 refers to a vertex past the 4"));
  // What the JSON says each primitive makes, by mode: 6 indices are 2 triangles, 4 in a strip
  // or a fan.
  for (const auto& [mode, triangles, triangle_mode] :
       {std::tuple{4, 2u, true}, std::tuple{5, 4u, true}, std::tuple{6, 4u, true}}) {
    std::vector<GltfPrimitiveFaces> primitives;
    ASSERT_TRUE(CheckGltfStructure(Square(3, mode), 1000, &primitives).ok());
    ASSERT_EQ(primitives.size(), 1u);
    EXPECT_EQ(primitives[0].triangles, triangles) << mode;
    EXPECT_EQ(primitives[0].triangle_mode, triangle_mode) << mode;
    EXPECT_EQ(primitives[0].vertices, 4u);
    EXPECT_EQ(primitives[0].indices_accessor, "1");
    EXPECT_EQ(primitives[0].position_accessor, "0");
  }
}

// assimp 5.2 reads point and line indices unchecked: a LINE_LOOP index past the vertex count
// crashed it (a mesh_upload_fuzzer finding, now a corpus seed). Indexed points and lines are
// refused before assimp, with valid indices too, naming the primitive and its mode.
TEST(GltfChecksTest, IndexedPointAndLinePrimitivesAreRefusedNamingTheMode) {
  for (const auto& [mode, name] : {std::pair{0, "POINTS"}, std::pair{1, "LINES"},
                                   std::pair{2, "LINE_LOOP"}, std::pair{3, "LINE_STRIP"}}) {
    for (uint16_t last : {uint16_t{3}, uint16_t{65535}}) {
      const auto loaded = LoadMeshFromBytes(Square(last, mode), {.format = MeshFormat::kGltf});
      ASSERT_FALSE(loaded.ok()) << mode;
      EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument);
      EXPECT_THAT(loaded.status().message(),
                  AllOf(HasSubstr(absl::StrCat("glTF mesh 0 primitive 0 draws indexed ", name,
                                               " (mode ", mode, ")")),
                        HasSubstr("triangles only")))
          << mode;
    }
  }
  EXPECT_TRUE(LoadMeshFromBytes(Square(3, 4), {.format = MeshFormat::kGltf}).ok());
}

// assimp 5.2 leaked on a POSITION accessor of SCALAR integers and indices of VEC3 floats (a
// mesh_upload_fuzzer finding, now a corpus seed): both are refused, naming the accessor and
// what the specification allows.
TEST(GltfChecksTest, MistypedPositionAndIndexAccessorsAreRefusedNamingThem) {
  std::string swapped = Square(3);
  const std::string from = R"("attributes": {"POSITION": 0}, "indices": 1)";
  const size_t at = swapped.find(from);
  ASSERT_NE(at, std::string::npos);
  swapped.replace(at, from.size(), R"("attributes": {"POSITION": 1}, "indices": 0)");
  const auto loaded = LoadMeshFromBytes(swapped, {.format = MeshFormat::kGltf});
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(loaded.status().message(),
              HasSubstr("glTF mesh 0 primitive 0: its POSITION accessor 1 is SCALAR with "
                        "componentType 5123; positions must be VEC3 of FLOAT"));
  std::string float_indices = Square(3);
  const std::string index_type = R"("componentType": 5123, "count": 6, "type": "SCALAR")";
  const size_t i = float_indices.find(index_type);
  ASSERT_NE(i, std::string::npos);
  float_indices.replace(i, index_type.size(),
                        R"("componentType": 5126, "count": 6, "type": "SCALAR")");
  EXPECT_THAT(LoadMeshFromBytes(float_indices, {.format = MeshFormat::kGltf}).status().message(),
              HasSubstr("its indices accessor 1 is SCALAR with componentType 5126; indices "
                        "must be SCALAR of UNSIGNED_BYTE"));
}

// assimp 5.2 counts a strip's or a fan's faces as corners - 2, a line strip's as corners - 1,
// in unsigned arithmetic: a LINE_STRIP without positions made it allocate 2^32 - 1 faces (64 GB;
// a mesh_upload_fuzzer finding, now a corpus seed). Too few corners are refused before assimp,
// naming the primitive, its mode and its count; three are one triangle.
TEST(GltfChecksTest, StripsAndFansTooShortForAFaceAreRefusedNamingTheCount) {
  const auto replaced = [](std::string doc, const std::string& from, const std::string& to) {
    const size_t at = doc.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) doc.replace(at, from.size(), to);
    return doc;
  };
  const std::string index_count = R"("count": 6, "type": "SCALAR")";
  const std::string position_count = R"("count": 4, "type": "VEC3")";
  for (const auto& [mode, name] : {std::pair{5, "TRIANGLE_STRIP"}, std::pair{6, "TRIANGLE_FAN"}}) {
    for (int corners : {0, 1, 2}) {
      const std::string count = absl::StrCat(R"("count": )", corners);
      const std::string indexed =
          replaced(Square(3, mode), index_count, count + R"(, "type": "SCALAR")");
      EXPECT_THAT(LoadMeshFromBytes(indexed, {.format = MeshFormat::kGltf}).status().message(),
                  AllOf(HasSubstr(absl::StrCat("glTF mesh 0 primitive 0 is a ", name, " (mode ",
                                               mode, ") of ", corners, " indices")),
                        HasSubstr("needs at least 3")));
      const std::string unindexed = replaced(replaced(Square(3, mode), R"(, "indices": 1)", ""),
                                             position_count, count + R"(, "type": "VEC3")");
      EXPECT_THAT(LoadMeshFromBytes(unindexed, {.format = MeshFormat::kGltf}).status().message(),
                  HasSubstr(absl::StrCat(name, " (mode ", mode, ") of ", corners, " vertices")));
    }
    const std::string three =
        replaced(Square(3, mode), index_count, R"("count": 3, "type": "SCALAR")");
    const auto loaded = LoadMeshFromBytes(three, {.format = MeshFormat::kGltf});
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    EXPECT_EQ(loaded->mesh.num_faces(), 1);
  }
  const std::string no_positions =
      replaced(replaced(Square(3, 3), R"(, "indices": 1)", ""), R"({"POSITION": 0})", "{}");
  const absl::Status line_strip = CheckGltfStructure(no_positions, 1000);
  EXPECT_EQ(line_strip.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(line_strip.message(),
              HasSubstr("is a LINE_STRIP (mode 3) of 0 vertices (it has no POSITION attribute)"));
}

}  // namespace
}  // namespace graspd
