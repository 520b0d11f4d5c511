#include "server/redis_blob_store.h"

#include <hiredis/hiredis.h>
#include <sys/time.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace graspd::server {
namespace {

using Clock = std::chrono::steady_clock;

timeval ToTimeval(std::chrono::milliseconds ms) {
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(ms.count() / 1000);
  tv.tv_usec = static_cast<suseconds_t>((ms.count() % 1000) * 1000);
  return tv;
}

std::string Seconds(std::chrono::milliseconds ms) {
  return absl::StrFormat("%.1f", static_cast<double>(ms.count()) / 1e3);
}

}  // namespace

absl::StatusOr<RedisBlobStoreOptions> ParseRedisAddress(absl::string_view address,
                                                        RedisBlobStoreOptions options) {
  const size_t colon = address.rfind(':');
  if (colon == absl::string_view::npos || colon == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("\"", address, "\" is not HOST:PORT (e.g. 127.0.0.1:6379)"));
  }
  absl::string_view host = address.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  int port = 0;
  if (host.empty() || !absl::SimpleAtoi(address.substr(colon + 1), &port) || port < 1 ||
      port > 65535) {
    return absl::InvalidArgumentError(absl::StrCat(
        "\"", address, "\" is not HOST:PORT with a port from 1 to 65535 (e.g. 127.0.0.1:6379)"));
  }
  options.host = std::string(host);
  options.port = port;
  return options;
}

struct RedisBlobStore::Reply {
  explicit Reply(void* reply) : reply(static_cast<redisReply*>(reply)) {}
  ~Reply() {
    if (reply != nullptr) freeReplyObject(reply);
  }
  Reply(const Reply&) = delete;
  Reply& operator=(const Reply&) = delete;
  redisReply* reply;
};

void RedisBlobStore::ContextFree::operator()(redisContext* context) const { redisFree(context); }

RedisBlobStore::RedisBlobStore(RedisBlobStoreOptions options) : options_(std::move(options)) {
  if (!options_.log) {
    options_.log = [](absl::string_view line) {
      const std::string text = absl::StrCat(line, "\n");
      std::fwrite(text.data(), 1, text.size(), stderr);
      std::fflush(stderr);
    };
  }
  options_.backoff_min = std::max(options_.backoff_min, std::chrono::milliseconds(1));
  options_.backoff_max = std::max(options_.backoff_max, options_.backoff_min);
}

RedisBlobStore::~RedisBlobStore() = default;

std::string RedisBlobStore::address() const {
  return absl::StrCat(options_.host, ":", options_.port);
}

RedisTierStats& RedisBlobStore::TierLocked(absl::string_view key) {
  if (key.substr(0, 5) == "mesh:") return stats_.mesh;
  if (key.substr(0, 5) == "hier:") return stats_.hierarchy;
  return stats_.other;
}

RedisBlobStore::Context RedisBlobStore::Acquire(bool* reused) {
  *reused = false;
  {
    absl::MutexLock lock(&mu_);
    if (!idle_.empty()) {
      Context context = std::move(idle_.back());
      idle_.pop_back();
      *reused = true;
      return context;
    }
    if (down_) {
      if (Clock::now() < down_until_ || probing_) {
        ++stats_.skipped;
        return nullptr;
      }
      probing_ = true;  // this caller probes; the others keep skipping until it is done
    }
  }
  Context context(redisConnectWithTimeout(options_.host.c_str(), options_.port,
                                          ToTimeval(options_.connect_timeout)));
  if (context == nullptr || context->err != 0) {
    const std::string why = context == nullptr ? "out of memory" : context->errstr;
    {
      absl::MutexLock lock(&mu_);
      ++stats_.connect_failures;
    }
    NoteFailure(absl::StrCat("connect: ", why));
    return nullptr;
  }
  if (redisSetTimeout(context.get(), ToTimeval(options_.command_timeout)) != REDIS_OK) {
    NoteFailure(absl::StrCat("setting the timeout: ", context->errstr));
    return nullptr;
  }
  absl::MutexLock lock(&mu_);
  ++stats_.connects;
  return context;
}

void RedisBlobStore::Release(Context context) {
  absl::MutexLock lock(&mu_);
  if (context->err == 0 && idle_.size() < options_.pool_size) idle_.push_back(std::move(context));
}

void RedisBlobStore::NoteFailure(absl::string_view what) {
  std::vector<Context> stale;  // freed outside the lock
  std::chrono::milliseconds backoff{0};
  {
    absl::MutexLock lock(&mu_);
    stale.swap(idle_);  // after a failure the others are suspect too
    probing_ = false;
    backoff_ = down_ ? std::min(2 * backoff_, options_.backoff_max) : options_.backoff_min;
    down_ = true;
    down_until_ = Clock::now() + backoff_;
    backoff = backoff_;
  }
  Log(absl::StrCat("graspd redis ", address(), ": ", what,
                   "; using local caches only, next try in ", Seconds(backoff), " s"));
}

void RedisBlobStore::NoteSuccess() {
  bool recovered = false;
  {
    absl::MutexLock lock(&mu_);
    recovered = down_;
    down_ = false;
    probing_ = false;
    backoff_ = std::chrono::milliseconds(0);
  }
  if (recovered) Log(absl::StrCat("graspd redis ", address(), ": reachable again"));
}

RedisBlobStore::Outcome RedisBlobStore::Command(const std::vector<absl::string_view>& argv,
                                                std::string* value) {
  std::vector<const char*> args;
  std::vector<size_t> lengths;
  for (absl::string_view arg : argv) {
    args.push_back(arg.data());
    lengths.push_back(arg.size());
  }
  for (int attempt = 0; attempt < 2; ++attempt) {
    bool reused = false;
    Context context = Acquire(&reused);
    if (context == nullptr) return Outcome::kError;
    errno = 0;
    Reply reply(redisCommandArgv(context.get(), static_cast<int>(args.size()), args.data(),
                                 lengths.data()));
    if (reply.reply == nullptr) {
      // The connection is unusable. A pooled one that the server closed (Redis restarted,
      // idle timeout) is retried once on a fresh connection; a timeout is not (it would
      // double the wait on a slow Redis).
      const int saved_errno = errno;
      const bool closed =
          context->err == REDIS_ERR_EOF ||
          (context->err == REDIS_ERR_IO && (saved_errno == ECONNRESET || saved_errno == EPIPE));
      const std::string why =
          saved_errno == EAGAIN || saved_errno == EWOULDBLOCK
              ? absl::StrCat("no answer within ", options_.command_timeout.count(), " ms")
              : std::string(context->errstr);
      context.reset();
      if (reused && closed && attempt == 0) {
        std::vector<Context> stale;
        absl::MutexLock lock(&mu_);
        stale.swap(idle_);
        continue;
      }
      NoteFailure(absl::StrCat(argv[0], ": ", why.empty() ? "I/O error" : why));
      return Outcome::kError;
    }
    const redisReply& r = *reply.reply;
    switch (r.type) {
      case REDIS_REPLY_STRING:
        if (value != nullptr) value->assign(r.str, r.len);
        Release(std::move(context));
        NoteSuccess();
        return Outcome::kValue;
      case REDIS_REPLY_NIL:
        Release(std::move(context));
        NoteSuccess();
        return Outcome::kNil;
      case REDIS_REPLY_STATUS:
      case REDIS_REPLY_INTEGER:
        Release(std::move(context));
        NoteSuccess();
        return Outcome::kOk;
      case REDIS_REPLY_ERROR: {
        const std::string why(r.str, r.len);
        Release(std::move(context));  // the connection itself is fine
        NoteFailure(absl::StrCat(argv[0], " answered ", why));
        return Outcome::kError;
      }
      default:
        Release(std::move(context));
        NoteFailure(absl::StrCat(argv[0], ": unexpected reply type ", r.type));
        return Outcome::kError;
    }
  }
  return Outcome::kError;
}

std::optional<std::string> RedisBlobStore::Get(absl::string_view key) {
  const std::string full = absl::StrCat(options_.key_prefix, key);
  std::string value;
  const Outcome outcome = Command({"GET", full}, &value);
  absl::MutexLock lock(&mu_);
  RedisTierStats& tier = TierLocked(key);
  switch (outcome) {
    case Outcome::kValue:
      ++tier.hits;
      tier.bytes_read += static_cast<int64_t>(value.size());
      return value;
    case Outcome::kNil:
      ++tier.misses;
      return std::nullopt;
    default:
      ++tier.errors;
      return std::nullopt;
  }
}

void RedisBlobStore::Put(absl::string_view key, std::string value) {
  if (value.size() > options_.max_entry_bytes) {
    absl::MutexLock lock(&mu_);
    ++TierLocked(key).too_large;
    return;
  }
  const std::string full = absl::StrCat(options_.key_prefix, key);
  const std::string ttl = absl::StrCat(std::max<int64_t>(1, options_.ttl.count()));
  const Outcome outcome = Command({"SET", full, value, "EX", ttl}, nullptr);
  absl::MutexLock lock(&mu_);
  RedisTierStats& tier = TierLocked(key);
  if (outcome == Outcome::kOk) {
    ++tier.puts;
    tier.bytes_written += static_cast<int64_t>(value.size());
  } else {
    ++tier.errors;
  }
}

void RedisBlobStore::Discard(absl::string_view key, absl::string_view reason) {
  const std::string full = absl::StrCat(options_.key_prefix, key);
  Log(absl::StrCat("graspd redis ", address(), ": discarding corrupt entry ", full, ": ", reason));
  const Outcome outcome = Command({"DEL", full}, nullptr);
  absl::MutexLock lock(&mu_);
  RedisTierStats& tier = TierLocked(key);
  ++tier.discarded;
  if (outcome == Outcome::kError) ++tier.errors;
}

RedisStoreStats RedisBlobStore::stats() const {
  absl::MutexLock lock(&mu_);
  RedisStoreStats stats = stats_;
  stats.healthy = !down_;
  return stats;
}

}  // namespace graspd::server
