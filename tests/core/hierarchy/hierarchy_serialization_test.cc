// MeshHierarchy::Serialize / Deserialize: round trip, corruption, truncation, versions.
#include <cstdint>
#include <cstring>
#include <string>

#include "core/hierarchy/mesh_hierarchy.h"
#include "gtest/gtest.h"
#include "tests/core/hierarchy/test_meshes.h"

namespace graspd {
namespace {

const MeshHierarchy& Spot() {
  static const MeshHierarchy* h = [] {
    absl::StatusOr<MeshHierarchy> built =
        MeshHierarchy::Build(testing::LoadTestMesh("spot.obj"), {});
    if (!built.ok()) std::abort();
    return new MeshHierarchy(*std::move(built));
  }();
  return *h;
}

void ExpectSameHierarchy(const MeshHierarchy& a, const MeshHierarchy& b) {
  ASSERT_EQ(a.num_levels(), b.num_levels());
  EXPECT_EQ(a.frame().center, b.frame().center);
  EXPECT_EQ(a.frame().scale, b.frame().scale);
  EXPECT_EQ(a.options().coarsening_steps, b.options().coarsening_steps);
  EXPECT_EQ(a.options().top_faces, b.options().top_faces);
  EXPECT_EQ(a.stopped_early(), b.stopped_early());
  EXPECT_EQ(a.stop_reason(), b.stop_reason());
  for (int l = 0; l < a.num_levels(); ++l) {
    SCOPED_TRACE(l);
    const HierarchyLevel& x = a.level(l);
    const HierarchyLevel& y = b.level(l);
    EXPECT_EQ(x.mesh_N.vertices, y.mesh_N.vertices);
    EXPECT_EQ(x.mesh_N.faces, y.mesh_N.faces);
    EXPECT_EQ(x.target_faces, y.target_faces);
    EXPECT_EQ(x.matching_frame.center, y.matching_frame.center);
    EXPECT_EQ(x.matching_frame.scale, y.matching_frame.scale);
    ASSERT_EQ(x.contacts.num_faces(), y.contacts.num_faces());
    EXPECT_EQ(x.contacts.usable_mask(), y.contacts.usable_mask());
    for (int f = 0; f < x.contacts.num_faces(); ++f) {
      ASSERT_EQ(x.contacts.midpoint(f), y.contacts.midpoint(f));
      ASSERT_EQ(x.contacts.inward_normal(f), y.contacts.inward_normal(f));
    }
    for (int f = 0; f < x.contacts.num_faces(); f += 97) {
      EXPECT_EQ(x.contacts.Neighbourhood(f, 2), y.contacts.Neighbourhood(f, 2));
    }
  }
  for (int fine = 0; fine + 1 < a.num_levels(); ++fine) {
    for (int cf = 0; cf < a.level(fine + 1).contacts.num_faces(); ++cf) {
      ASSERT_EQ(a.MatchDown(fine, cf), b.MatchDown(fine, cf)) << fine << " " << cf;
    }
  }
}

TEST(HierarchySerializationTest, RoundTripIsIdentical) {
  const MeshHierarchy& h = Spot();
  const std::string blob = h.Serialize();
  absl::StatusOr<MeshHierarchy> back = MeshHierarchy::Deserialize(blob);
  ASSERT_TRUE(back.ok()) << back.status();
  ExpectSameHierarchy(h, *back);
  EXPECT_EQ(back->Serialize(), blob);
  EXPECT_EQ(back->ByteSize(), h.ByteSize());
  EXPECT_GT(h.ByteSize(), blob.size());  // derived data (adjacency, trees) on top
}

TEST(HierarchySerializationTest, RoundTripOfAnEarlyStoppedHierarchy) {
  absl::StatusOr<MeshHierarchy> cube = MeshHierarchy::Build(testing::LoadTestMesh("cube.obj"), {});
  ASSERT_TRUE(cube.ok());
  absl::StatusOr<MeshHierarchy> back = MeshHierarchy::Deserialize(cube->Serialize());
  ASSERT_TRUE(back.ok()) << back.status();
  ExpectSameHierarchy(*cube, *back);
}

TEST(HierarchySerializationTest, EveryFlippedByteIsDetected) {
  const std::string blob = Spot().Serialize();
  // Every byte of the header, then a stride through the body, then every byte of the tail.
  for (size_t i = 0; i < blob.size(); i += (i < 256 || i + 256 > blob.size()) ? 1 : 4099) {
    for (unsigned char mask : {0x01, 0x80}) {
      std::string bad = blob;
      bad[i] = static_cast<char>(static_cast<unsigned char>(bad[i]) ^ mask);
      const absl::Status st = MeshHierarchy::Deserialize(bad).status();
      ASSERT_EQ(st.code(), absl::StatusCode::kDataLoss) << "byte " << i << ": " << st;
    }
  }
}

TEST(HierarchySerializationTest, TruncationIsDetected) {
  const std::string blob = Spot().Serialize();
  for (size_t n : {size_t{0}, size_t{1}, size_t{7}, size_t{8}, size_t{12}, size_t{19}, size_t{64},
                   blob.size() / 2, blob.size() - 9, blob.size() - 8, blob.size() - 1}) {
    const absl::Status st = MeshHierarchy::Deserialize(blob.substr(0, n)).status();
    EXPECT_EQ(st.code(), absl::StatusCode::kDataLoss) << "length " << n << ": " << st;
  }
  EXPECT_EQ(MeshHierarchy::Deserialize(blob + "x").status().code(), absl::StatusCode::kDataLoss);
}

uint64_t Fnv1a64(const std::string& s, size_t n) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(s[i]);
    h *= 0x100000001b3ull;
  }
  return h;
}

TEST(HierarchySerializationTest, UnknownVersionIsAFailedPrecondition) {
  std::string blob = Spot().Serialize();
  const uint32_t version = 3;
  std::memcpy(blob.data() + 8, &version, sizeof(version));  // after the 8-byte magic
  const uint64_t sum = Fnv1a64(blob, blob.size() - 8);      // a well-formed future blob
  std::memcpy(blob.data() + blob.size() - 8, &sum, sizeof(sum));
  const absl::Status st = MeshHierarchy::Deserialize(blob).status();
  EXPECT_EQ(st.code(), absl::StatusCode::kFailedPrecondition) << st;
}

TEST(HierarchySerializationTest, GarbageIsDataLoss) {
  EXPECT_EQ(MeshHierarchy::Deserialize(std::string(1000, 'z')).status().code(),
            absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace graspd
