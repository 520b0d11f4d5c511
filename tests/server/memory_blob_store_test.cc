// MemoryBlobStore: byte-bounded LRU eviction, oversize entries, replacement, concurrency.
#include "server/memory_blob_store.h"

#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"

namespace graspd::server {
namespace {

// Each entry below costs 1 (key) + 9 (value) = 10 bytes.
const std::string kValue(9, 'v');

TEST(MemoryBlobStoreTest, GetReturnsWhatWasPut) {
  MemoryBlobStore store(100);
  EXPECT_EQ(store.Get("a"), std::nullopt);
  store.Put("a", "payload");
  EXPECT_EQ(store.Get("a"), "payload");
  EXPECT_EQ(store.stats().bytes, 1u + 7u);
}

TEST(MemoryBlobStoreTest, DiscardDropsTheEntry) {
  MemoryBlobStore store(100);
  store.Put("a", "payload");
  store.Discard("a", "corrupt");
  EXPECT_EQ(store.Get("a"), std::nullopt);
  store.Discard("never-put", "corrupt");  // a no-op
  EXPECT_EQ(store.stats().entries, 0u);
}

TEST(MemoryBlobStoreTest, EvictsLeastRecentlyUsedByBytes) {
  MemoryBlobStore store(30);
  store.Put("a", kValue);
  store.Put("b", kValue);
  store.Put("c", kValue);
  ASSERT_EQ(store.stats().bytes, 30u);
  ASSERT_TRUE(store.Get("a").has_value());  // a is now the most recently used; b the least
  store.Put("d", kValue);
  EXPECT_FALSE(store.Get("b").has_value());
  EXPECT_TRUE(store.Get("a").has_value());
  EXPECT_TRUE(store.Get("c").has_value());
  EXPECT_TRUE(store.Get("d").has_value());
  const MemoryBlobStoreStats stats = store.stats();
  EXPECT_EQ(stats.bytes, 30u);
  EXPECT_EQ(stats.entries, 3u);
  EXPECT_EQ(stats.evictions, 1);
}

TEST(MemoryBlobStoreTest, LargeEntryEvictsAsManyAsNeeded) {
  MemoryBlobStore store(30);
  store.Put("a", kValue);
  store.Put("b", kValue);
  store.Put("c", kValue);
  store.Put("e", std::string(19, 'x'));  // 20 bytes: a and b must go
  EXPECT_FALSE(store.Get("a").has_value());
  EXPECT_FALSE(store.Get("b").has_value());
  EXPECT_TRUE(store.Get("c").has_value());
  EXPECT_EQ(store.Get("e"), std::string(19, 'x'));
  EXPECT_EQ(store.stats().evictions, 2);
}

TEST(MemoryBlobStoreTest, EntryLargerThanCapacityIsNotStored) {
  MemoryBlobStore store(10);
  store.Put("a", std::string(8, 'v'));   // 9 bytes: fits
  store.Put("k", std::string(10, 'x'));  // 11 bytes: never fits
  EXPECT_FALSE(store.Get("k").has_value());
  EXPECT_TRUE(store.Get("a").has_value()) << "an oversize Put must not evict others";
  EXPECT_EQ(store.stats().rejected, 1);
  EXPECT_EQ(store.stats().evictions, 0);
}

TEST(MemoryBlobStoreTest, OversizeReplacementDropsTheOldValue) {
  MemoryBlobStore store(10);
  store.Put("a", "old");
  store.Put("a", std::string(20, 'x'));
  EXPECT_FALSE(store.Get("a").has_value()) << "a stale value must not survive a newer Put";
  EXPECT_EQ(store.stats().bytes, 0u);
}

TEST(MemoryBlobStoreTest, ReplacingAKeyChargesItOnce) {
  MemoryBlobStore store(100);
  store.Put("a", "12345");
  store.Put("a", "123");
  EXPECT_EQ(store.Get("a"), "123");
  EXPECT_EQ(store.stats().bytes, 4u);
  EXPECT_EQ(store.stats().entries, 1u);
}

TEST(MemoryBlobStoreTest, ConcurrentUseStaysWithinCapacity) {
  constexpr size_t kCapacity = 1000;
  MemoryBlobStore store(kCapacity);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&store, t] {
      for (int i = 0; i < 2000; ++i) {
        const std::string key = absl::StrCat(t, "-", i % 50);
        store.Put(key, std::string(static_cast<size_t>(i % 40), 'x'));
        store.Get(absl::StrCat((t + 1) % 4, "-", i % 50));
      }
    });
  }
  for (auto& th : threads) th.join();
  const MemoryBlobStoreStats stats = store.stats();
  EXPECT_LE(stats.bytes, kCapacity);
  EXPECT_GT(stats.entries, 0u);
  EXPECT_GT(stats.evictions, 0);
}

}  // namespace
}  // namespace graspd::server
