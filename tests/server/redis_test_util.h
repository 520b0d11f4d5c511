// A real redis-server for tests: on 127.0.0.1, a free port, no persistence (--save ''
// --appendonly no), started and killed by the test, every wait bounded. Plus a raw hiredis
// connection for a test to look at (or tamper with) what graspd stored.
//
//   RedisServerProcess redis;
//   ASSERT_TRUE(redis.Start());
//   RedisBlobStore store({.host = "127.0.0.1", .port = redis.port()});
//   redis.Command({"SET", "graspd:v1:hier:...", "garbage"});
#pragma once

#include <fcntl.h>
#include <hiredis/hiredis.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

extern char** environ;

namespace graspd::testing {

// A port the kernel had free a moment ago (bound to 127.0.0.1, then released).
inline int FreeLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  int port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  close(fd);
  return port;
}

inline std::string RedisServerBinary() {
#ifdef GRASPD_REDIS_SERVER
  return GRASPD_REDIS_SERVER;
#else
  return "/usr/bin/redis-server";
#endif
}

inline bool HaveRedisServer() { return access(RedisServerBinary().c_str(), X_OK) == 0; }

class RedisServerProcess {
 public:
  RedisServerProcess() = default;
  RedisServerProcess(const RedisServerProcess&) = delete;
  RedisServerProcess& operator=(const RedisServerProcess&) = delete;
  ~RedisServerProcess() { Kill(); }

  // Starts redis-server and waits (≤ 10 s) until it answers PING. `port` 0: a free one (kept
  // across restarts, so a test can restart Redis where its clients expect it).
  ::testing::AssertionResult Start(int port = 0) {
    if (port == 0) port = port_ != 0 ? port_ : FreeLoopbackPort();
    port_ = port;
    const std::string port_text = std::to_string(port_);
    std::vector<std::string> args = {RedisServerBinary(),
                                     "--bind",
                                     "127.0.0.1",
                                     "--port",
                                     port_text,
                                     "--save",
                                     "",
                                     "--appendonly",
                                     "no",
                                     "--daemonize",
                                     "no",
                                     "--dir",
                                     ::testing::TempDir(),
                                     "--loglevel",
                                     "warning",
                                     "--enable-debug-command",
                                     "yes"};
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    const int spawned = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0) {
      pid_ = -1;
      return ::testing::AssertionFailure() << "cannot start " << args[0];
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      if (std::optional<std::string> pong = Command({"PING"}); pong == "PONG") {
        return ::testing::AssertionSuccess();
      }
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return ::testing::AssertionFailure() << "redis-server exited during start-up";
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return ::testing::AssertionFailure() << "redis-server did not answer PING in 10 s";
  }

  // SIGKILL and reap; a no-op when not running.
  void Kill() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  void Signal(int signal) {
    if (pid_ > 0) kill(pid_, signal);
  }

  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  bool running() const { return pid_ > 0; }

  // One command on a fresh connection (1 s timeouts): a string or status reply as text, an
  // integer as its decimal text, "(nil)" for nil; nullopt on any error.
  std::optional<std::string> Command(const std::vector<std::string>& argv) const {
    const timeval tv{1, 0};
    redisContext* context = redisConnectWithTimeout("127.0.0.1", port_, tv);
    if (context == nullptr) return std::nullopt;
    std::optional<std::string> result;
    if (context->err == 0 && redisSetTimeout(context, tv) == REDIS_OK) {
      std::vector<const char*> args;
      std::vector<size_t> lengths;
      for (const std::string& arg : argv) {
        args.push_back(arg.data());
        lengths.push_back(arg.size());
      }
      auto* reply = static_cast<redisReply*>(
          redisCommandArgv(context, static_cast<int>(args.size()), args.data(), lengths.data()));
      if (reply != nullptr) {
        switch (reply->type) {
          case REDIS_REPLY_STRING:
          case REDIS_REPLY_STATUS:
            result = std::string(reply->str, reply->len);
            break;
          case REDIS_REPLY_INTEGER:
            result = std::to_string(reply->integer);
            break;
          case REDIS_REPLY_NIL:
            result = "(nil)";
            break;
          default:
            break;
        }
        freeReplyObject(reply);
      }
    }
    redisFree(context);
    return result;
  }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
};

}  // namespace graspd::testing
