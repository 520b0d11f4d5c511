// A thread-safe, byte-bounded LRU cache of immutable shared values that builds each missing
// value once however many callers ask for it at the same time ("single flight"). The hierarchy
// cache and the mesh store are both this cache with their own key, value and size. Internal
// to server/.
//
//   SingleFlightCache<std::string, Thing> cache(64 << 20, [](const std::string&, const Thing& t) {
//     return t.ByteSize();
//   });
//   absl::StatusOr<std::shared_ptr<const Thing>> thing =
//       cache.GetOrBuild("key", [] { return MakeThing(); });
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "core/common/stop_token.h"
#include "server/byte_lru.h"

namespace graspd::server {

// Where GetOrBuild's value came from.
enum class CacheSource {
  kCache,   // already built and cached
  kJoined,  // another caller was building it; this one waited for that build
  kBuilt,   // this caller ran the builder
  // This caller ran the builder, and it found the value in the store shared by replicas
  // (Redis) instead of building it. Reported by MeshStore / HierarchyCache, never by this
  // cache itself.
  kShared,
};

struct SingleFlightCacheStats {
  size_t capacity_bytes = 0;
  size_t bytes = 0;  // charged bytes of the cached values
  size_t entries = 0;
  size_t in_flight = 0;        // builds running now
  int64_t hits = 0;            // GetOrBuild calls answered from the cache
  int64_t misses = 0;          // GetOrBuild calls that were not (= builds + joins)
  int64_t builds = 0;          // builder runs
  int64_t joins = 0;           // misses that waited for another caller's build
  int64_t build_failures = 0;  // builder runs that returned an error (never cached)
  int64_t evictions = 0;       // values dropped to make room
  int64_t not_stored = 0;      // built values larger than the whole capacity
};

// Thread-safe. Values are shared_ptr<const T>: a caller holding one keeps it alive even after
// the cache evicts it. Values being built are not in the LRU, so they are never evicted; they
// enter it (most recently used) when their build succeeds. Errors are returned to the builder
// and every waiter of that build, and are not cached: the next call builds again.
template <typename Key, typename T>
class SingleFlightCache {
 public:
  using Ptr = std::shared_ptr<const T>;
  using Builder = std::function<absl::StatusOr<Ptr>()>;
  // Bytes to charge for one cached value (the key's own heap included if it matters).
  using Sizer = std::function<size_t(const Key&, const T&)>;

  SingleFlightCache(size_t capacity_bytes, Sizer sizer)
      : sizer_(std::move(sizer)), lru_(capacity_bytes) {}

  // The cached value for `key`, or the result of running `build` once: a caller that finds a
  // build of `key` in flight waits for it and gets its result (value or error). `build` runs
  // on the calling thread without the cache's lock held; it must not throw (an exception is
  // caught and becomes Internal) and must not call back into this cache for the same key.
  // `source` (optional) says where the value came from. `stop` (optional) lets a *waiting*
  // caller give up: Cancelled, or DeadlineExceeded if its deadline passed; the build itself
  // carries on for the others (the builder sees its own stop token, if it takes one).
  absl::StatusOr<Ptr> GetOrBuild(const Key& key, const Builder& build,
                                 CacheSource* source = nullptr, const StopToken* stop = nullptr) {
    std::shared_ptr<Flight> flight;
    {
      absl::MutexLock lock(&mu_);
      if (Ptr* cached = lru_.Find(key)) {
        ++hits_;
        if (source != nullptr) *source = CacheSource::kCache;
        return *cached;
      }
      ++misses_;
      if (auto it = in_flight_.find(key); it != in_flight_.end()) {
        flight = it->second;
        ++joins_;
        if (source != nullptr) *source = CacheSource::kJoined;
        if (absl::Status waited = WaitLocked(*flight, stop); !waited.ok()) return waited;
        return flight->result;
      }
      flight = std::make_shared<Flight>();
      in_flight_.emplace(key, flight);
      ++builds_;
    }
    if (source != nullptr) *source = CacheSource::kBuilt;
    absl::StatusOr<Ptr> result = RunBuilder(build);
    absl::MutexLock lock(&mu_);
    in_flight_.erase(key);
    if (result.ok()) {
      if (!lru_.Insert(key, *result, sizer_(key, **result))) ++not_stored_;
    } else {
      ++build_failures_;
    }
    flight->result = result;
    flight->done = true;  // waiters' Await conditions re-check when mu_ is released
    return result;
  }

  // The cached value for `key` or nullptr; neither builds nor counts as a hit or a miss, and
  // leaves the recency order alone (for introspection such as GetMesh).
  Ptr Peek(const Key& key) const {
    absl::MutexLock lock(&mu_);
    const Ptr* cached = lru_.Peek(key);
    return cached == nullptr ? nullptr : *cached;
  }

  // Like Peek, but marks the entry most recently used and counts a hit or a miss.
  Ptr Find(const Key& key) {
    absl::MutexLock lock(&mu_);
    Ptr* cached = lru_.Find(key);
    ++(cached == nullptr ? misses_ : hits_);
    return cached == nullptr ? nullptr : *cached;
  }

  SingleFlightCacheStats stats() const {
    absl::MutexLock lock(&mu_);
    return {.capacity_bytes = lru_.capacity_bytes(),
            .bytes = lru_.bytes(),
            .entries = lru_.size(),
            .in_flight = in_flight_.size(),
            .hits = hits_,
            .misses = misses_,
            .builds = builds_,
            .joins = joins_,
            .build_failures = build_failures_,
            .evictions = lru_.evictions(),
            .not_stored = not_stored_};
  }

 private:
  struct Flight {
    bool done = false;  // guarded by the cache's mu_
    absl::StatusOr<Ptr> result = absl::UnknownError("build not finished");
  };

  // How often a waiter with a stop token re-checks it.
  static constexpr absl::Duration kStopPollInterval = absl::Milliseconds(5);

  // Waits (mu_ held) until `flight` is done or `stop` asks to give up.
  absl::Status WaitLocked(Flight& flight, const StopToken* stop)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    const absl::Condition done(&flight.done);
    if (stop == nullptr) {
      mu_.Await(done);
      return absl::OkStatus();
    }
    while (!mu_.AwaitWithTimeout(done, kStopPollInterval)) {
      if (stop->StopRequested()) {
        return stop->DeadlinePassed()
                   ? absl::DeadlineExceededError(
                         "deadline passed while waiting for a build another request started")
                   : absl::CancelledError(
                         "cancelled while waiting for a build another request started");
      }
    }
    return absl::OkStatus();
  }
  static absl::StatusOr<Ptr> RunBuilder(const Builder& build) {
    absl::StatusOr<Ptr> result = absl::InternalError("builder threw an exception");
    try {
      result = build();
    } catch (const std::exception& e) {
      result = absl::InternalError(absl::StrCat("builder threw: ", e.what()));
    } catch (...) {
    }
    if (result.ok() && *result == nullptr) result = absl::InternalError("builder returned null");
    return result;
  }

  const Sizer sizer_;
  mutable absl::Mutex mu_;
  ByteLru<Key, Ptr> lru_ ABSL_GUARDED_BY(mu_);
  absl::flat_hash_map<Key, std::shared_ptr<Flight>> in_flight_ ABSL_GUARDED_BY(mu_);
  int64_t hits_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t misses_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t builds_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t joins_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t build_failures_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t not_stored_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace graspd::server
