// The BlobStore shared by graspd replicas: a Redis server (graspd --redis HOST:PORT). Keys are
// namespaced and versioned (options.key_prefix, "graspd:v1:" + the caller's key, e.g.
// "graspd:v1:mesh:<sha256>", "graspd:v1:hier:<sha256>:<u>:<o>"); every value is SET with a TTL
// and values larger than options.max_entry_bytes are not sent.
//
//   RedisBlobStore redis({.host = "127.0.0.1", .port = 6379});
//   redis.Put("mesh:" + id, bytes);                    // best effort
//   std::optional<std::string> v = redis.Get("mesh:" + id);  // nullopt: miss or Redis trouble
//
// Failure model: this is a cache, so nothing here ever fails a request. An unreachable, slow
// or misbehaving Redis reads as a miss and drops Puts: every connect and every command is
// bounded by the timeouts (hiredis redisConnectWithTimeout + redisSetTimeout), the first
// failure logs one line and starts a backoff during which calls return at once without
// touching the network (so a dead Redis costs a request nothing but a branch), and after it
// one caller probes with a fresh connection (doubling the backoff on failure, logging on
// recovery). Entries the callers find corrupt are DELeted (Discard) and counted.
//
// Thread-safe: hiredis contexts are not, so each call takes a connection of its own from a
// small pool (connections are made lazily, at most options.pool_size idle ones are kept). A
// single connection under a mutex would serialise the workers' GETs and SETs of multi-MB
// values (a few ms each) and let one slow command stall every request; with the pool they
// overlap and the number of connections is bounded by the number of concurrent callers
// (graspd's worker threads).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "server/blob_store.h"

struct redisContext;

namespace graspd::server {

struct RedisBlobStoreOptions {
  std::string host = "127.0.0.1";
  int port = 6379;
  std::string key_prefix = "graspd:v1:";
  std::chrono::milliseconds connect_timeout{200};
  std::chrono::milliseconds command_timeout{200};  // per socket read/write
  std::chrono::seconds ttl{24 * 3600};             // EX of every SET
  size_t max_entry_bytes = size_t{64} << 20;       // larger values are not stored
  size_t pool_size = 4;                            // idle connections kept
  // After a failure, no call touches Redis for backoff_min, doubling per failed probe up to
  // backoff_max; reset by a success.
  std::chrono::milliseconds backoff_min{500};
  std::chrono::milliseconds backoff_max{8000};
  // One line per event (Redis down, back, corrupt entry). Default: stderr.
  std::function<void(absl::string_view)> log;
};

// "HOST:PORT" (host a name, an IPv4 address or a bracketed IPv6 one) into options.host/port.
absl::StatusOr<RedisBlobStoreOptions> ParseRedisAddress(absl::string_view address,
                                                        RedisBlobStoreOptions options = {});

// Counters of one kind of entry (the first segment of the key: "mesh", "hier", other).
struct RedisTierStats {
  int64_t hits = 0;        // Gets that returned a value
  int64_t misses = 0;      // Gets Redis answered with nil
  int64_t errors = 0;      // Gets and Puts that failed (timeout, I/O, error reply, backoff)
  int64_t puts = 0;        // values stored
  int64_t too_large = 0;   // Puts not sent: larger than max_entry_bytes
  int64_t discarded = 0;   // entries callers found corrupt (and that were DELeted)
  int64_t bytes_read = 0;  // of values returned by Gets
  int64_t bytes_written = 0;
};

struct RedisStoreStats {
  RedisTierStats mesh;       // keys "mesh:..."
  RedisTierStats hierarchy;  // keys "hier:..."
  RedisTierStats other;
  int64_t connects = 0;          // connections made
  int64_t connect_failures = 0;  // connects that failed or timed out
  int64_t skipped = 0;           // calls answered at once because Redis was backing off
  bool healthy = true;           // false while backing off after a failure
};

class RedisBlobStore final : public BlobStore {
 public:
  explicit RedisBlobStore(RedisBlobStoreOptions options);
  ~RedisBlobStore() override;
  RedisBlobStore(const RedisBlobStore&) = delete;
  RedisBlobStore& operator=(const RedisBlobStore&) = delete;

  std::optional<std::string> Get(absl::string_view key) override;
  void Put(absl::string_view key, std::string value) override;
  void Discard(absl::string_view key, absl::string_view reason) override;

  RedisStoreStats stats() const;
  const RedisBlobStoreOptions& options() const { return options_; }
  // options.host:port, for logs.
  std::string address() const;

 private:
  struct ContextFree {
    void operator()(redisContext* context) const;
  };
  using Context = std::unique_ptr<redisContext, ContextFree>;
  struct Reply;  // a redisReply, freed when it goes away
  enum class Outcome { kValue, kNil, kOk, kError };

  // Runs one command (argv form) on a pooled or new connection. kValue with `*value` for a
  // bulk string, kNil, kOk for a status/integer reply, kError otherwise (logged, counted by
  // the caller).
  Outcome Command(const std::vector<absl::string_view>& argv, std::string* value);
  // A connection, or null when backing off / the connect failed (`*reused`: from the pool).
  Context Acquire(bool* reused);
  void Release(Context context);
  void NoteFailure(absl::string_view what);
  void NoteSuccess();
  RedisTierStats& TierLocked(absl::string_view key) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void Log(absl::string_view line) const { options_.log(line); }

  RedisBlobStoreOptions options_;

  mutable absl::Mutex mu_;
  std::vector<Context> idle_ ABSL_GUARDED_BY(mu_);
  // Backoff: no call before down_until_; one probe at a time after it.
  bool down_ ABSL_GUARDED_BY(mu_) = false;
  bool probing_ ABSL_GUARDED_BY(mu_) = false;
  std::chrono::steady_clock::time_point down_until_ ABSL_GUARDED_BY(mu_);
  std::chrono::milliseconds backoff_ ABSL_GUARDED_BY(mu_){0};
  RedisStoreStats stats_ ABSL_GUARDED_BY(mu_);
};

}  // namespace graspd::server
