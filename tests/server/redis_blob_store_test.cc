// RedisBlobStore against a real redis-server on 127.0.0.1 (started and killed here): put/get,
// namespaced keys, TTL, size bound, discard, misses; unreachable, black-holed and slow Redis
// answer quickly (no hang) and back off; reconnection after a restart; concurrent use. Then
// MeshStore and HierarchyCache with Redis behind them: a second "replica" loads what the first
// stored, corrupt entries are detected, never served, deleted and rebuilt.
#include "server/redis_blob_store.h"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "core/common/content_hash.h"
#include "core/hierarchy/mesh_hierarchy.h"
#include "gtest/gtest.h"
#include "server/hierarchy_cache.h"
#include "server/memory_blob_store.h"
#include "server/mesh_store.h"
#include "tests/server/redis_test_util.h"
#include "tests/test_support.h"

namespace graspd::server {
namespace {

using Clock = std::chrono::steady_clock;
using graspd::testing::RedisServerProcess;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Collects the store's log lines.
struct LogLines {
  absl::Mutex mu;
  std::vector<std::string> lines;
  std::function<void(absl::string_view)> sink() {
    return [this](absl::string_view line) {
      absl::MutexLock lock(&mu);
      lines.emplace_back(line);
    };
  }
  size_t size() {
    absl::MutexLock lock(&mu);
    return lines.size();
  }
  std::string all() {
    absl::MutexLock lock(&mu);
    std::string text;
    for (const std::string& line : lines) absl::StrAppend(&text, line, "\n");
    return text;
  }
};

class RedisBlobStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!graspd::testing::HaveRedisServer()) GTEST_SKIP() << "no redis-server installed";
    ASSERT_TRUE(redis_.Start());
  }

  RedisBlobStoreOptions Options(int port = 0) {
    RedisBlobStoreOptions options;
    options.host = "127.0.0.1";
    options.port = port == 0 ? redis_.port() : port;
    options.backoff_min = std::chrono::milliseconds(100);
    options.backoff_max = std::chrono::milliseconds(400);
    options.log = log_.sink();
    return options;
  }

  RedisServerProcess redis_;
  LogLines log_;
};

TEST(RedisAddressTest, ParsesHostAndPort) {
  absl::StatusOr<RedisBlobStoreOptions> a = ParseRedisAddress("10.0.0.7:6380");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->host, "10.0.0.7");
  EXPECT_EQ(a->port, 6380);
  absl::StatusOr<RedisBlobStoreOptions> b = ParseRedisAddress("[::1]:6379");
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->host, "::1");
  for (const char* bad : {"", "redis", ":6379", "host:", "host:0", "host:70000", "host:x"}) {
    EXPECT_FALSE(ParseRedisAddress(bad).ok()) << bad;
  }
}

TEST_F(RedisBlobStoreTest, PutThenGetUnderNamespacedKeyWithTtl) {
  RedisBlobStoreOptions options = Options();
  options.ttl = std::chrono::seconds(3600);
  RedisBlobStore store(options);
  const std::string value("bytes\0with\0nuls\r\n", 17);
  store.Put("mesh:abc", value);
  EXPECT_EQ(store.Get("mesh:abc"), value);
  // Stored under the versioned namespace, with the TTL.
  EXPECT_EQ(redis_.Command({"GET", "graspd:v1:mesh:abc"}), value);
  int64_t ttl = -3;
  ASSERT_TRUE(absl::SimpleAtoi(redis_.Command({"TTL", "graspd:v1:mesh:abc"}).value_or("x"), &ttl));
  EXPECT_GT(ttl, 3500);
  EXPECT_LE(ttl, 3600);
  EXPECT_EQ(store.Get("mesh:other"), std::nullopt);
  store.Put("hier:abc:4:100", "h");
  EXPECT_EQ(store.Get("hier:abc:4:100"), "h");

  const RedisStoreStats stats = store.stats();
  EXPECT_EQ(stats.mesh.puts, 1);
  EXPECT_EQ(stats.mesh.hits, 1);
  EXPECT_EQ(stats.mesh.misses, 1);
  EXPECT_EQ(stats.mesh.errors, 0);
  EXPECT_EQ(stats.mesh.bytes_read, 17);
  EXPECT_EQ(stats.mesh.bytes_written, 17);
  EXPECT_EQ(stats.hierarchy.puts, 1);
  EXPECT_EQ(stats.hierarchy.hits, 1);
  EXPECT_EQ(stats.connects, 1);  // one pooled connection did it all
  EXPECT_TRUE(stats.healthy);
  EXPECT_EQ(log_.size(), 0u) << log_.all();
}

TEST_F(RedisBlobStoreTest, ExpiredEntryIsAMiss) {
  RedisBlobStoreOptions options = Options();
  options.ttl = std::chrono::seconds(1);
  RedisBlobStore store(options);
  store.Put("mesh:short", "v");
  EXPECT_EQ(store.Get("mesh:short"), "v");
  std::this_thread::sleep_for(std::chrono::milliseconds(2100));
  EXPECT_EQ(store.Get("mesh:short"), std::nullopt);
}

TEST_F(RedisBlobStoreTest, ValuesAboveTheBoundAreNotStored) {
  RedisBlobStoreOptions options = Options();
  options.max_entry_bytes = 1000;
  RedisBlobStore store(options);
  store.Put("hier:big", std::string(1001, 'x'));
  store.Put("hier:fits", std::string(1000, 'y'));
  EXPECT_EQ(store.Get("hier:big"), std::nullopt);
  EXPECT_EQ(store.Get("hier:fits"), std::string(1000, 'y'));
  EXPECT_EQ(redis_.Command({"EXISTS", "graspd:v1:hier:big"}), "0");
  EXPECT_EQ(store.stats().hierarchy.too_large, 1);
  EXPECT_EQ(store.stats().hierarchy.puts, 1);
}

TEST_F(RedisBlobStoreTest, DiscardDeletesAndLogsOnce) {
  RedisBlobStore store(Options());
  store.Put("hier:bad", "garbage");
  store.Discard("hier:bad", "checksum mismatch");
  EXPECT_EQ(redis_.Command({"EXISTS", "graspd:v1:hier:bad"}), "0");
  EXPECT_EQ(store.stats().hierarchy.discarded, 1);
  ASSERT_EQ(log_.size(), 1u);
  EXPECT_NE(log_.all().find("discarding corrupt entry graspd:v1:hier:bad: checksum mismatch"),
            std::string::npos)
      << log_.all();
}

TEST_F(RedisBlobStoreTest, UnreachableRedisFailsFastAndBacksOff) {
  const int dead_port = graspd::testing::FreeLoopbackPort();  // nothing listens there
  RedisBlobStoreOptions options = Options(dead_port);
  options.backoff_min = std::chrono::seconds(2);  // the loop below stays inside it
  options.backoff_max = std::chrono::seconds(2);
  RedisBlobStore store(options);
  const Clock::time_point start = Clock::now();
  EXPECT_EQ(store.Get("mesh:a"), std::nullopt);
  store.Put("mesh:a", "v");  // dropped, at once
  for (int i = 0; i < 100; ++i) EXPECT_EQ(store.Get("mesh:a"), std::nullopt);
  EXPECT_LT(SecondsSince(start), 0.5);
  const RedisStoreStats stats = store.stats();
  EXPECT_FALSE(stats.healthy);
  EXPECT_EQ(stats.connect_failures, 1);  // the others were skipped by the backoff
  EXPECT_EQ(stats.skipped, 101);
  EXPECT_EQ(stats.mesh.errors, 102);
  EXPECT_EQ(log_.size(), 1u) << log_.all();
  EXPECT_NE(log_.all().find("using local caches only"), std::string::npos) << log_.all();
}

TEST_F(RedisBlobStoreTest, BlackHoledRedisTimesOut) {
  // A listener that never accepts nor answers: the connect completes (backlog), the GET's
  // read must time out.
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  ASSERT_EQ(listen(fd, 16), 0);
  ASSERT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  RedisBlobStoreOptions options = Options(ntohs(addr.sin_port));
  options.command_timeout = std::chrono::milliseconds(200);
  RedisBlobStore store(options);
  const Clock::time_point start = Clock::now();
  EXPECT_EQ(store.Get("hier:x"), std::nullopt);
  const double first = SecondsSince(start);
  EXPECT_GE(first, 0.15);
  EXPECT_LT(first, 1.0);
  EXPECT_EQ(store.Get("hier:x"), std::nullopt);  // backing off: no second wait
  EXPECT_LT(SecondsSince(start) - first, 0.05);
  EXPECT_EQ(store.stats().hierarchy.errors, 2);
  close(fd);
}

TEST_F(RedisBlobStoreTest, SlowRedisTimesOutThenRecovers) {
  RedisBlobStore store(Options());
  store.Put("mesh:s", "v");
  // Redis busy for 1.5 s (DEBUG SLEEP blocks the server).
  std::thread sleeper([&] { redis_.Command({"DEBUG", "SLEEP", "1.5"}); });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const Clock::time_point start = Clock::now();
  EXPECT_EQ(store.Get("mesh:s"), std::nullopt);
  EXPECT_LT(SecondsSince(start), 0.6);
  sleeper.join();
  // After the backoff (100 ms) the next call reconnects.
  std::optional<std::string> value;
  const Clock::time_point deadline = Clock::now() + std::chrono::seconds(5);
  while (!(value = store.Get("mesh:s")).has_value() && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(value, "v");
  EXPECT_TRUE(store.stats().healthy);
  EXPECT_NE(log_.all().find("reachable again"), std::string::npos) << log_.all();
}

TEST_F(RedisBlobStoreTest, ReconnectsAfterRedisRestarts) {
  RedisBlobStore store(Options());
  store.Put("mesh:r", "v1");
  EXPECT_EQ(store.Get("mesh:r"), "v1");
  redis_.Kill();
  EXPECT_EQ(store.Get("mesh:r"), std::nullopt);                 // the pooled connection is dead
  ASSERT_TRUE(redis_.Start());                                  // same port, empty
  std::this_thread::sleep_for(std::chrono::milliseconds(450));  // > backoff
  store.Put("mesh:r", "v2");
  EXPECT_EQ(store.Get("mesh:r"), "v2");
  EXPECT_TRUE(store.stats().healthy);
}

TEST_F(RedisBlobStoreTest, StaleConnectionAfterRestartIsRetriedTransparently) {
  RedisBlobStore store(Options());
  store.Put("mesh:t", "v1");
  redis_.Kill();
  ASSERT_TRUE(redis_.Start());  // the pooled connection is now closed by the peer
  store.Put("mesh:t", "v2");    // retried once on a fresh connection: no error, no backoff
  EXPECT_EQ(store.Get("mesh:t"), "v2");
  EXPECT_EQ(store.stats().mesh.errors, 0);
  EXPECT_TRUE(store.stats().healthy);
}

TEST_F(RedisBlobStoreTest, ConcurrentCallersGetTheirOwnValues) {
  RedisBlobStore store(Options());
  constexpr int kThreads = 8;
  constexpr int kRounds = 50;
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kRounds; ++i) {
        const std::string key = absl::StrCat("mesh:", t, ":", i);
        const std::string value(1000 + 37 * t + i, static_cast<char>('a' + t));
        store.Put(key, value);
        if (store.Get(key) != value) ++wrong;
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(wrong, 0);
  const RedisStoreStats stats = store.stats();
  EXPECT_EQ(stats.mesh.hits, kThreads * kRounds);
  EXPECT_LE(stats.connects, kThreads);
}

// --- the caches with Redis behind them --------------------------------------------------------

std::string Spot() {
  return graspd::testing::ReadFileOrDie(graspd::testing::TestDataPath("meshes/spot.obj"));
}

// The same tiering with the in-process store behind both "replicas" (runs without Redis).
TEST(SharedTierTest, MemoryBlobStoreBehindTwoReplicas) {
  MemoryBlobStore shared(64 << 20);
  MeshStore a({.shared = &shared});
  MeshStore b({.shared = &shared});
  absl::StatusOr<MeshPutResult> put = a.Put(Spot(), MeshFormat::kObj);
  ASSERT_TRUE(put.ok()) << put.status();
  CacheSource source = CacheSource::kBuilt;
  std::shared_ptr<const MeshRecord> fetched = b.GetOrFetch(put->record->id, nullptr, &source);
  ASSERT_NE(fetched, nullptr);
  EXPECT_EQ(source, CacheSource::kShared);
  HierarchyCache ha(64 << 20, &shared);
  HierarchyCache hb(64 << 20, &shared);
  const HierarchyKey key{.mesh_id = put->record->id, .coarsening_steps = 1, .top_faces = 1000};
  int builds = 0;
  auto build = [&] {
    ++builds;
    return HierarchyCache::Build(fetched->loaded.mesh, key.options());
  };
  ASSERT_TRUE(ha.GetOrBuildWithSource(key, build, &source).ok());
  EXPECT_EQ(source, CacheSource::kBuilt);
  ASSERT_TRUE(hb.GetOrBuildWithSource(key, build, &source).ok());
  EXPECT_EQ(source, CacheSource::kShared);
  EXPECT_EQ(builds, 1);
}

TEST_F(RedisBlobStoreTest, MeshUploadedToOneReplicaLoadsOnAnother) {
  RedisBlobStore redis_a(Options());
  RedisBlobStore redis_b(Options());
  MeshStore a({.shared = &redis_a});
  MeshStore b({.shared = &redis_b});
  const std::string bytes = Spot();
  absl::StatusOr<MeshPutResult> put = a.Put(bytes, MeshFormat::kObj);
  ASSERT_TRUE(put.ok()) << put.status();
  const std::string id = put->record->id;
  EXPECT_EQ(b.Get(id), nullptr);  // Get stays local
  CacheSource source = CacheSource::kBuilt;
  std::shared_ptr<const MeshRecord> fetched = b.GetOrFetch(id, nullptr, &source);
  ASSERT_NE(fetched, nullptr);
  EXPECT_EQ(source, CacheSource::kShared);
  EXPECT_EQ(fetched->id, id);
  EXPECT_EQ(fetched->format, MeshFormat::kObj);
  EXPECT_EQ(fetched->stats.faces, put->record->stats.faces);
  EXPECT_EQ(fetched->loaded.mesh.faces, put->record->loaded.mesh.faces);
  EXPECT_EQ(b.GetOrFetch(id, nullptr, &source), fetched);
  EXPECT_EQ(source, CacheSource::kCache);
  EXPECT_EQ(redis_b.stats().mesh.hits, 1);
  // Unknown everywhere.
  EXPECT_EQ(b.GetOrFetch(std::string(64, '0'), nullptr, &source), nullptr);
}

TEST_F(RedisBlobStoreTest, CorruptMeshEntryIsNotServedAndIsDeleted) {
  RedisBlobStore redis_a(Options());
  MeshStore a({.shared = &redis_a});
  const std::string bytes = Spot();
  const std::string id = Sha256Hex(bytes);
  ASSERT_TRUE(a.Put(bytes, MeshFormat::kObj).ok());
  const std::string key = "graspd:v1:mesh:" + id;
  for (const std::string& garbage :
       {std::string("garbage"), MeshStore::SharedValue(bytes.substr(0, bytes.size() / 2),
                                                       MeshFormat::kObj) /* truncated */}) {
    ASSERT_EQ(redis_.Command({"SET", key, garbage}), "OK");
    RedisBlobStore redis_c(Options());
    MeshStore c({.shared = &redis_c});
    EXPECT_EQ(c.GetOrFetch(id), nullptr);
    EXPECT_EQ(redis_.Command({"EXISTS", key}), "0");
    EXPECT_EQ(redis_c.stats().mesh.discarded, 1);
  }
  // A new upload stores it again.
  RedisBlobStore redis_d(Options());
  MeshStore d({.shared = &redis_d});
  ASSERT_TRUE(d.Put(bytes, MeshFormat::kObj).ok());
  EXPECT_EQ(redis_.Command({"EXISTS", key}), "1");
}

class SharedHierarchyTest : public RedisBlobStoreTest {
 protected:
  void SetUp() override {
    RedisBlobStoreTest::SetUp();
    if (IsSkipped()) return;
    absl::StatusOr<LoadedMesh> loaded = LoadMeshFromBytes(Spot(), {.format = MeshFormat::kObj});
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    mesh_ = loaded->mesh;
  }
  HierarchyCache::Builder Builder(std::atomic<int>* builds) {
    return [this, builds] {
      ++*builds;
      return HierarchyCache::Build(mesh_, key_.options());
    };
  }
  TriangleMesh mesh_;
  const HierarchyKey key_{.mesh_id = std::string(64, 'a'), .coarsening_steps = 2, .top_faces = 500};
};

TEST_F(SharedHierarchyTest, BuiltOnceAcrossReplicas) {
  RedisBlobStore redis_a(Options());
  RedisBlobStore redis_b(Options());
  HierarchyCache a(64 << 20, &redis_a);
  HierarchyCache b(64 << 20, &redis_b);
  std::atomic<int> builds{0};
  CacheSource source = CacheSource::kCache;
  absl::StatusOr<HierarchyCache::Ptr> built =
      a.GetOrBuildWithSource(key_, Builder(&builds), &source);
  ASSERT_TRUE(built.ok()) << built.status();
  EXPECT_EQ(source, CacheSource::kBuilt);
  const std::string key = "graspd:v1:hier:" + std::string(64, 'a') + ":2:500";
  int64_t ttl = 0;
  ASSERT_TRUE(absl::SimpleAtoi(redis_.Command({"TTL", key}).value_or("x"), &ttl));
  EXPECT_GT(ttl, 0);
  absl::StatusOr<HierarchyCache::Ptr> loaded =
      b.GetOrBuildWithSource(key_, Builder(&builds), &source);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(source, CacheSource::kShared);
  EXPECT_EQ(builds, 1);
  EXPECT_EQ((*loaded)->Serialize(), (*built)->Serialize());
  bool from_cache = false;
  ASSERT_TRUE(b.GetOrBuild(key_, Builder(&builds), &from_cache).ok());
  EXPECT_TRUE(from_cache);
  EXPECT_EQ(redis_b.stats().hierarchy.hits, 1);
  EXPECT_EQ(redis_a.stats().hierarchy.puts, 1);
}

TEST_F(SharedHierarchyTest, CorruptEntryIsRebuiltAndOverwritten) {
  RedisBlobStore redis_a(Options());
  HierarchyCache a(64 << 20, &redis_a);
  std::atomic<int> builds{0};
  ASSERT_TRUE(a.GetOrBuild(key_, Builder(&builds)).ok());
  const std::string key = "graspd:v1:hier:" + std::string(64, 'a') + ":2:500";
  const std::string good = redis_.Command({"GET", key}).value_or("");
  ASSERT_TRUE(MeshHierarchy::Deserialize(good).ok());
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x5a;
  const std::vector<std::string> corrupt = {"garbage", good.substr(0, good.size() - 9), flipped};
  for (const std::string& bad : corrupt) {
    ASSERT_EQ(redis_.Command({"SET", key, bad}), "OK");
    RedisBlobStore redis_c(Options());
    HierarchyCache c(64 << 20, &redis_c);
    CacheSource source = CacheSource::kCache;
    const int before = builds;
    absl::StatusOr<HierarchyCache::Ptr> rebuilt =
        c.GetOrBuildWithSource(key_, Builder(&builds), &source);
    ASSERT_TRUE(rebuilt.ok()) << rebuilt.status();
    EXPECT_EQ(source, CacheSource::kBuilt);
    EXPECT_EQ(builds, before + 1);
    EXPECT_EQ(redis_c.stats().hierarchy.discarded, 1);
    // Overwritten with a valid entry.
    EXPECT_EQ(redis_.Command({"GET", key}), good);
  }
  // Valid, but of other options: not served either.
  HierarchyKey other = key_;
  other.top_faces = 400;
  ASSERT_EQ(redis_.Command({"SET", "graspd:v1:hier:" + std::string(64, 'a') + ":2:400", good}),
            "OK");
  RedisBlobStore redis_d(Options());
  HierarchyCache d(64 << 20, &redis_d);
  CacheSource source = CacheSource::kCache;
  ASSERT_TRUE(d.GetOrBuildWithSource(
                   other, [&] { return HierarchyCache::Build(mesh_, other.options()); }, &source)
                  .ok());
  EXPECT_EQ(source, CacheSource::kBuilt);
  EXPECT_EQ(redis_d.stats().hierarchy.discarded, 1);
}

TEST_F(SharedHierarchyTest, DeadRedisFallsBackToLocalBuildsQuickly) {
  RedisBlobStore dead(Options(graspd::testing::FreeLoopbackPort()));
  HierarchyCache cache(64 << 20, &dead);
  std::atomic<int> builds{0};
  CacheSource source = CacheSource::kCache;
  const Clock::time_point start = Clock::now();
  ASSERT_TRUE(cache.GetOrBuildWithSource(key_, Builder(&builds), &source).ok());
  EXPECT_EQ(source, CacheSource::kBuilt);
  EXPECT_EQ(builds, 1);
  EXPECT_LT(SecondsSince(start), 5.0);
  EXPECT_GE(dead.stats().hierarchy.errors, 1);
}

}  // namespace
}  // namespace graspd::server
