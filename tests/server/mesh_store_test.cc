// MeshStore: ids are content hashes, repeated uploads are cheap, bad bytes are rejected by
// the loader, the store is bounded by bytes.
#include "server/mesh_store.h"

#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "core/common/content_hash.h"
#include "gtest/gtest.h"
#include "tests/test_support.h"

namespace graspd::server {
namespace {

std::string CubeBytes() {
  return graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/cube.obj"));
}

TEST(MeshStoreTest, PutStoresTheLoadedMeshUnderItsSha256) {
  MeshStore store;
  const std::string bytes = CubeBytes();
  absl::StatusOr<MeshPutResult> put = store.Put(bytes, MeshFormat::kObj);
  ASSERT_TRUE(put.ok()) << put.status();
  EXPECT_FALSE(put->already_present);
  const MeshRecord& record = *put->record;
  EXPECT_EQ(record.id, Sha256Hex(bytes));
  EXPECT_EQ(record.format, MeshFormat::kObj);
  EXPECT_EQ(record.upload_bytes, bytes.size());
  EXPECT_EQ(record.stats.faces, 12);
  EXPECT_EQ(record.stats.vertices, 8);
  EXPECT_TRUE(record.stats.closed);
  // A unit cube centred at the origin: the farthest corner is sqrt(3)/2 away.
  constexpr double kTolerance = 1e-12;
  EXPECT_NEAR(record.stats.bounding_radius, std::sqrt(3.0) / 2.0, kTolerance);
  EXPECT_EQ(record.loaded.mesh.num_faces(), 12);
  EXPECT_EQ(store.Get(record.id), put->record);
}

// PutHashed (UploadMesh hashes the chunks as they come) is Put with the hash given.
TEST(MeshStoreTest, PutHashedIsPutUnderTheGivenSha256) {
  MeshStore store;
  const std::string bytes = CubeBytes();
  absl::StatusOr<MeshPutResult> hashed = store.PutHashed(Sha256Hex(bytes), bytes, MeshFormat::kObj);
  ASSERT_TRUE(hashed.ok()) << hashed.status();
  EXPECT_FALSE(hashed->already_present);
  EXPECT_EQ(hashed->record->id, Sha256Hex(bytes));
  EXPECT_EQ(hashed->record->stats.faces, 12);
  absl::StatusOr<MeshPutResult> put = store.Put(bytes, MeshFormat::kObj);
  ASSERT_TRUE(put.ok()) << put.status();
  EXPECT_TRUE(put->already_present);
  EXPECT_EQ(put->record, hashed->record);
}

TEST(MeshStoreTest, SameBytesTwiceReturnTheExistingRecordWithoutLoading) {
  MeshStore store;
  const std::string bytes = CubeBytes();
  absl::StatusOr<MeshPutResult> first = store.Put(bytes, MeshFormat::kObj);
  ASSERT_TRUE(first.ok());
  // With the same hint, or none, the second Put does not load the bytes again.
  for (MeshFormat hint : {MeshFormat::kObj, MeshFormat::kAuto}) {
    absl::StatusOr<MeshPutResult> second = store.Put(bytes, hint);
    ASSERT_TRUE(second.ok()) << second.status();
    EXPECT_TRUE(second->already_present);
    EXPECT_EQ(second->record, first->record);
  }
  EXPECT_EQ(store.stats().builds, 1);
  EXPECT_EQ(store.stats().entries, 1u);
}

// Issue 15: OBJ bytes uploaded with the format PLY failed on a fresh server and succeeded once
// the same bytes were held. A hint now fails the same way whether or not the bytes are held.
TEST(MeshStoreTest, AFormatHintIsHonouredTheSameWayWhetherOrNotTheBytesAreHeld) {
  const std::string bytes = CubeBytes();
  for (MeshFormat hint : {MeshFormat::kPly, MeshFormat::kStl, MeshFormat::kOff, MeshFormat::kGltf,
                          MeshFormat::kGlb}) {
    MeshStore fresh;
    const absl::Status refused = fresh.Put(bytes, hint).status();
    ASSERT_EQ(refused.code(), absl::StatusCode::kInvalidArgument) << refused;
    MeshStore holding;
    ASSERT_TRUE(holding.Put(bytes, MeshFormat::kAuto).ok());
    EXPECT_EQ(holding.Put(bytes, hint).status(), refused) << MeshFormatName(hint);
    // The held mesh stays, and the right hint still finds it without loading.
    absl::StatusOr<MeshPutResult> again = holding.Put(bytes, MeshFormat::kObj);
    ASSERT_TRUE(again.ok()) << again.status();
    EXPECT_TRUE(again->already_present);
    EXPECT_EQ(holding.stats().builds, 1);
  }
}

TEST(MeshStoreTest, AGzipUploadDecompressingPastTheLimitIsRefused) {
  // 1 MiB of zeros compress to about 1 KiB.
  const std::string bomb = graspd::testing::Gzip(std::string(1 << 20, '\0'));
  MeshStore store({.max_decompressed_bytes = 1 << 16});
  const absl::Status s = store.Put(bomb, MeshFormat::kObj).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kResourceExhausted) << s;
  EXPECT_NE(s.message().find("more than the limit of 65536 bytes"), std::string::npos) << s;
}

TEST(MeshStoreTest, DifferentBytesGetDifferentIds) {
  MeshStore store;
  absl::StatusOr<MeshPutResult> a = store.Put(CubeBytes(), MeshFormat::kObj);
  absl::StatusOr<MeshPutResult> b = store.Put(CubeBytes() + "\n# same cube\n", MeshFormat::kObj);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->record->id, b->record->id);
  EXPECT_FALSE(b->already_present);
}

TEST(MeshStoreTest, GarbageIsInvalidArgumentFromTheLoaderAndNotStored) {
  MeshStore store;
  const std::string garbage = "this is not a mesh \x01\x02\x03";
  absl::StatusOr<MeshPutResult> put = store.Put(garbage, MeshFormat::kAuto);
  EXPECT_EQ(put.status().code(), absl::StatusCode::kInvalidArgument) << put.status();
  EXPECT_FALSE(put.status().message().empty());
  EXPECT_EQ(store.Get(Sha256Hex(garbage)), nullptr);
  EXPECT_EQ(store.stats().entries, 0u);
  // Errors are not cached: the same garbage is validated (and rejected) again.
  EXPECT_EQ(store.Put(garbage, MeshFormat::kAuto).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(store.stats().builds, 2);
}

TEST(MeshStoreTest, UnknownIdIsNull) {
  MeshStore store;
  EXPECT_EQ(store.Get(Sha256Hex("never uploaded")), nullptr);
}

TEST(MeshStoreTest, MeshLargerThanTheStoreIsInvalidArgument) {
  MeshStore store({.capacity_bytes = 64});
  absl::StatusOr<MeshPutResult> put = store.Put(CubeBytes(), MeshFormat::kObj);
  EXPECT_EQ(put.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(put.status().message().find("mesh store"), absl::string_view::npos) << put.status();
}

TEST(MeshStoreTest, EvictsLeastRecentlyUsedMeshes) {
  const std::string a = CubeBytes();
  const std::string b = a + "\n# b\n";
  const std::string c = a + "\n# c\n";
  size_t one = 0;
  {
    MeshStore probe;
    ASSERT_TRUE(probe.Put(a, MeshFormat::kObj).ok());
    one = probe.stats().bytes;
  }
  MeshStore store({.capacity_bytes = 2 * one + one / 2});  // room for two cubes
  absl::StatusOr<MeshPutResult> put_a = store.Put(a, MeshFormat::kObj);
  absl::StatusOr<MeshPutResult> put_b = store.Put(b, MeshFormat::kObj);
  ASSERT_TRUE(put_a.ok() && put_b.ok());
  ASSERT_NE(store.Get(put_a->record->id), nullptr);  // a used last, b least recently
  ASSERT_TRUE(store.Put(c, MeshFormat::kObj).ok());
  EXPECT_EQ(store.Get(put_b->record->id), nullptr);
  EXPECT_NE(store.Get(put_a->record->id), nullptr);
  EXPECT_EQ(store.stats().evictions, 1);
  EXPECT_EQ(put_b->record->stats.faces, 12) << "a held record outlives its eviction";
}

TEST(MeshStoreTest, ConcurrentIdenticalUploadsLoadOnce) {
  MeshStore store;
  const std::string bytes = CubeBytes();
  constexpr int kThreads = 6;
  std::vector<std::shared_ptr<const MeshRecord>> got(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      absl::StatusOr<MeshPutResult> put = store.Put(bytes, MeshFormat::kObj);
      if (put.ok()) got[t] = put->record;
    });
  }
  for (auto& th : threads) th.join();
  ASSERT_NE(got[0], nullptr);
  for (const auto& record : got) EXPECT_EQ(record, got[0]);
  EXPECT_EQ(store.stats().builds, 1);
}

// Waiters for a concurrent load loaded nothing either: already_present (what the client is
// told) is false for the loader only, whether the others joined its load or came after it.
TEST(MeshStoreTest, OfConcurrentIdenticalUploadsOnlyTheLoaderReportsANewMesh) {
  MeshStore store;
  const std::string bytes =
      graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/spot.obj"));
  constexpr int kThreads = 6;
  std::vector<absl::StatusOr<MeshPutResult>> puts(kThreads, absl::UnknownError("not run"));
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] { puts[t] = store.Put(bytes, MeshFormat::kObj); });
  }
  for (auto& th : threads) th.join();
  int loaded = 0;
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_TRUE(puts[t].ok()) << puts[t].status();
    EXPECT_EQ(puts[t]->already_present, puts[t]->source != CacheSource::kBuilt) << "put " << t;
    loaded += puts[t]->source == CacheSource::kBuilt;
  }
  EXPECT_EQ(loaded, 1);
  EXPECT_EQ(store.stats().builds, 1);
}

}  // namespace
}  // namespace graspd::server
