// HierarchyCache: hits and misses, single flight, errors not cached, byte-bounded eviction,
// evicted values still usable, waiters giving up. Real (tiny) hierarchies of the cube.
#include "server/hierarchy_cache.h"

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "core/mesh/mesh_loader.h"
#include "gtest/gtest.h"
#include "tests/server/wait_util.h"
#include "tests/test_support.h"

namespace graspd::server {
namespace {

using testing::WaitUntil;
using Ptr = HierarchyCache::Ptr;

const TriangleMesh& Cube() {
  static const TriangleMesh* cube = [] {
    absl::StatusOr<LoadedMesh> loaded = LoadMeshFromBytes(
        graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/cube.obj")));
    if (!loaded.ok()) {
      ADD_FAILURE() << loaded.status();
      std::abort();
    }
    return new TriangleMesh(loaded->mesh);
  }();
  return *cube;
}

// Level 0 only: the cube has 12 faces, too few to coarsen.
constexpr HierarchyOptions kLevel0Only = {.coarsening_steps = 0, .top_faces = 4};

HierarchyKey Key(const std::string& mesh_id) { return {mesh_id, 0, 4}; }

absl::StatusOr<Ptr> BuildCube() { return HierarchyCache::Build(Cube(), kLevel0Only); }

// What one cached cube hierarchy is charged (ByteSize plus key, per hierarchy_cache.cc).
size_t ChargedBytes(const std::string& mesh_id) {
  HierarchyCache probe(size_t{1} << 30);
  EXPECT_TRUE(probe.GetOrBuild(Key(mesh_id), BuildCube).ok());
  return probe.stats().bytes;
}

TEST(HierarchyCacheTest, MissBuildsThenHitReturnsTheSamePointer) {
  HierarchyCache cache(size_t{1} << 30);
  int builds = 0;
  auto build = [&] {
    ++builds;
    return BuildCube();
  };
  bool from_cache = true;
  absl::StatusOr<Ptr> first = cache.GetOrBuild(Key("m"), build, &from_cache);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_FALSE(from_cache);
  EXPECT_EQ((*first)->level(0).mesh_N.num_faces(), 12);

  absl::StatusOr<Ptr> second = cache.GetOrBuild(Key("m"), build, &from_cache);
  ASSERT_TRUE(second.ok());
  EXPECT_TRUE(from_cache);
  EXPECT_EQ(*first, *second);
  EXPECT_EQ(builds, 1);

  const HierarchyCacheStats stats = cache.stats();
  EXPECT_EQ(stats.hits, 1);
  EXPECT_EQ(stats.misses, 1);
  EXPECT_EQ(stats.builds, 1);
  EXPECT_EQ(stats.entries, 1u);
  EXPECT_GE(stats.bytes, (*first)->ByteSize());
}

TEST(HierarchyCacheTest, KeyIncludesTheBuildOptions) {
  HierarchyCache cache(size_t{1} << 30);
  ASSERT_TRUE(cache.GetOrBuild({"m", 0, 4}, BuildCube).ok());
  bool from_cache = true;
  ASSERT_TRUE(cache.GetOrBuild({"m", 1, 4}, BuildCube, &from_cache).ok());
  EXPECT_FALSE(from_cache) << "another u is another hierarchy";
  ASSERT_TRUE(cache.GetOrBuild({"m", 0, 5}, BuildCube, &from_cache).ok());
  EXPECT_FALSE(from_cache) << "another o is another hierarchy";
  ASSERT_TRUE(cache.GetOrBuild({"n", 0, 4}, BuildCube, &from_cache).ok());
  EXPECT_FALSE(from_cache) << "another mesh is another hierarchy";
  EXPECT_EQ(cache.stats().builds, 4);
}

TEST(HierarchyCacheTest, ConcurrentCallersForOneKeyShareOneBuild) {
  constexpr int kThreads = 8;
  HierarchyCache cache(size_t{1} << 30);
  std::atomic<int> builds{0};
  std::atomic<bool> saw_all_waiters{false};
  auto build = [&]() -> absl::StatusOr<Ptr> {
    ++builds;
    // Hold the build open until every other caller is waiting for it, so the test really
    // exercises joining (bounded: fails below rather than hanging).
    saw_all_waiters = WaitUntil([&] { return cache.stats().joins == kThreads - 1; });
    return BuildCube();
  };
  std::vector<Ptr> got(kThreads);
  std::vector<int> from_cache(kThreads, -1);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      bool hit = true;
      absl::StatusOr<Ptr> h = cache.GetOrBuild(Key("m"), build, &hit);
      if (h.ok()) got[t] = *h;
      from_cache[t] = hit ? 1 : 0;
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_TRUE(saw_all_waiters);
  EXPECT_EQ(builds.load(), 1);
  ASSERT_NE(got[0], nullptr);
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(got[t], got[0]) << "thread " << t;
    EXPECT_EQ(from_cache[t], 0) << "nobody found it built: thread " << t;
  }
  const HierarchyCacheStats stats = cache.stats();
  EXPECT_EQ(stats.builds, 1);
  EXPECT_EQ(stats.joins, kThreads - 1);
  EXPECT_EQ(stats.misses, kThreads);
  EXPECT_EQ(stats.in_flight, 0u);
}

// The service counts a join as a hit (PlanResult.hierarchy_from_cache): the source overload
// tells it apart from a build.
TEST(HierarchyCacheTest, TheSourceSaysWhoBuiltWhoWaitedAndWhoFoundItCached) {
  constexpr int kThreads = 4;
  HierarchyCache cache(size_t{1} << 30);
  std::atomic<bool> saw_all_waiters{false};
  auto build = [&]() -> absl::StatusOr<Ptr> {
    saw_all_waiters = WaitUntil([&] { return cache.stats().joins == kThreads - 1; });
    return BuildCube();
  };
  std::vector<CacheSource> sources(kThreads, CacheSource::kCache);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back(
        [&, t] { EXPECT_TRUE(cache.GetOrBuildWithSource(Key("m"), build, &sources[t]).ok()); });
  }
  for (auto& th : threads) th.join();
  EXPECT_TRUE(saw_all_waiters);
  int built = 0;
  int joined = 0;
  for (CacheSource source : sources) {
    built += source == CacheSource::kBuilt;
    joined += source == CacheSource::kJoined;
  }
  EXPECT_EQ(built, 1);
  EXPECT_EQ(joined, kThreads - 1);
  CacheSource later = CacheSource::kBuilt;
  ASSERT_TRUE(cache.GetOrBuildWithSource(Key("m"), BuildCube, &later).ok());
  EXPECT_EQ(later, CacheSource::kCache);
}

TEST(HierarchyCacheTest, ErrorIsReturnedToWaitersAndNotCached) {
  constexpr int kThreads = 4;
  HierarchyCache cache(size_t{1} << 30);
  std::atomic<int> failing_builds{0};
  auto failing = [&]() -> absl::StatusOr<Ptr> {
    ++failing_builds;
    WaitUntil([&] { return cache.stats().joins == kThreads - 1; });
    return absl::InvalidArgumentError("bad mesh");
  };
  std::vector<absl::Status> statuses(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] { statuses[t] = cache.GetOrBuild(Key("m"), failing).status(); });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(failing_builds.load(), 1);
  for (const absl::Status& st : statuses) {
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(st.message(), "bad mesh");
  }
  EXPECT_EQ(cache.stats().entries, 0u);
  EXPECT_EQ(cache.stats().build_failures, 1);

  bool from_cache = true;
  absl::StatusOr<Ptr> retry = cache.GetOrBuild(Key("m"), BuildCube, &from_cache);
  ASSERT_TRUE(retry.ok()) << retry.status();
  EXPECT_FALSE(from_cache) << "the error must not have been cached";
  EXPECT_EQ(cache.stats().builds, 2);
}

TEST(HierarchyCacheTest, ThrowingOrNullBuilderBecomesInternal) {
  HierarchyCache cache(size_t{1} << 30);
  auto throwing = []() -> absl::StatusOr<Ptr> { throw std::runtime_error("boom"); };
  absl::StatusOr<Ptr> thrown = cache.GetOrBuild(Key("m"), throwing);
  EXPECT_EQ(thrown.status().code(), absl::StatusCode::kInternal);
  EXPECT_NE(thrown.status().message().find("boom"), absl::string_view::npos);
  auto null = []() -> absl::StatusOr<Ptr> { return Ptr(); };
  EXPECT_EQ(cache.GetOrBuild(Key("m"), null).status().code(), absl::StatusCode::kInternal);
  EXPECT_EQ(cache.stats().entries, 0u);
  EXPECT_TRUE(cache.GetOrBuild(Key("m"), BuildCube).ok());
}

TEST(HierarchyCacheTest, EvictsLeastRecentlyUsedByBytes) {
  const size_t one = ChargedBytes("a");
  ASSERT_GT(one, 0u);
  // Room for two cube hierarchies, not three (all keys have equally long ids).
  HierarchyCache cache(2 * one + one / 2);
  ASSERT_TRUE(cache.GetOrBuild(Key("a"), BuildCube).ok());
  ASSERT_TRUE(cache.GetOrBuild(Key("b"), BuildCube).ok());
  bool from_cache = false;
  ASSERT_TRUE(cache.GetOrBuild(Key("a"), BuildCube, &from_cache).ok());  // a used last
  ASSERT_TRUE(from_cache);
  ASSERT_TRUE(cache.GetOrBuild(Key("c"), BuildCube).ok());  // evicts b
  EXPECT_EQ(cache.Peek(Key("b")), nullptr);
  EXPECT_NE(cache.Peek(Key("a")), nullptr);
  EXPECT_NE(cache.Peek(Key("c")), nullptr);
  const HierarchyCacheStats stats = cache.stats();
  EXPECT_EQ(stats.evictions, 1);
  EXPECT_EQ(stats.entries, 2u);
  EXPECT_LE(stats.bytes, stats.capacity_bytes);
  ASSERT_TRUE(cache.GetOrBuild(Key("b"), BuildCube, &from_cache).ok());
  EXPECT_FALSE(from_cache) << "b was evicted, so it is built again";
}

TEST(HierarchyCacheTest, EvictedHierarchyStaysUsableByItsHolders) {
  const size_t one = ChargedBytes("a");
  HierarchyCache cache(one + one / 2);  // room for one
  absl::StatusOr<Ptr> a = cache.GetOrBuild(Key("a"), BuildCube);
  ASSERT_TRUE(a.ok());
  const Ptr held = *a;
  a = absl::UnknownError("dropped");  // only `held` keeps it now, besides the cache
  ASSERT_TRUE(cache.GetOrBuild(Key("b"), BuildCube).ok());
  ASSERT_EQ(cache.Peek(Key("a")), nullptr) << "a should have been evicted";
  EXPECT_EQ(cache.stats().evictions, 1);
  EXPECT_EQ(held.use_count(), 1) << "the cache must have let go of it";
  EXPECT_EQ(held->num_levels(), 1);
  EXPECT_EQ(held->level(0).mesh_N.num_faces(), 12);
  EXPECT_EQ(held->level(0).contacts.num_faces(), 12);
}

TEST(HierarchyCacheTest, HierarchyLargerThanCapacityIsReturnedButNotKept) {
  HierarchyCache cache(16);
  bool from_cache = true;
  absl::StatusOr<Ptr> h = cache.GetOrBuild(Key("a"), BuildCube, &from_cache);
  ASSERT_TRUE(h.ok());
  EXPECT_NE(*h, nullptr);
  EXPECT_EQ(cache.stats().entries, 0u);
  EXPECT_EQ(cache.stats().not_stored, 1);
  ASSERT_TRUE(cache.GetOrBuild(Key("a"), BuildCube, &from_cache).ok());
  EXPECT_FALSE(from_cache);
}

TEST(HierarchyCacheTest, WaiterWithStopTokenGivesUpWhileTheBuildCarriesOn) {
  HierarchyCache cache(size_t{1} << 30);
  absl::Notification release_build;
  std::thread builder([&] {
    bool ok = cache
                  .GetOrBuild(Key("m"),
                              [&] {
                                release_build.WaitForNotificationWithTimeout(absl::Seconds(20));
                                return BuildCube();
                              })
                  .ok();
    EXPECT_TRUE(ok);
  });
  ASSERT_TRUE(WaitUntil([&] { return cache.stats().in_flight == 1; }));

  StopToken cancelled;
  cancelled.RequestStop();
  EXPECT_EQ(cache.GetOrBuild(Key("m"), BuildCube, nullptr, &cancelled).status().code(),
            absl::StatusCode::kCancelled);
  StopToken expired(StopToken::Clock::now());
  EXPECT_EQ(cache.GetOrBuild(Key("m"), BuildCube, nullptr, &expired).status().code(),
            absl::StatusCode::kDeadlineExceeded);

  release_build.Notify();
  builder.join();
  EXPECT_EQ(cache.stats().builds, 1) << "giving up must not start another build";
  bool from_cache = false;
  EXPECT_TRUE(cache.GetOrBuild(Key("m"), BuildCube, &from_cache).ok());
  EXPECT_TRUE(from_cache);
}

}  // namespace
}  // namespace graspd::server
