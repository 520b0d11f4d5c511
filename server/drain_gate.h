// Counts the calls a service is serving, so that a shutdown can drain them: refuse new calls
// (UNAVAILABLE), wait for the ones in flight, then stop. gRPC's own Server::Shutdown(deadline)
// also waits for idle client connections to answer its graceful-GOAWAY ping (seconds on an
// idle channel); draining on this count first lets the server close at once when the last
// call is done.
//
//   if (!gate.TryEnter()) return Refuse(UNAVAILABLE);  // in the reactor's constructor
//   ...                                                 // serve the call
//   gate.Exit();                                        // in OnDone
//
//   gate.StartDraining();                               // on SIGTERM
//   if (!gate.WaitUntilIdle(absl::Now() + grace)) {
//     gate.CutOff();                                    // stop the calls still running, which
//     gate.WaitUntilIdle(absl::Now() + absl::Seconds(2));  // then end UNAVAILABLE "retry"
//   }
//   server->Shutdown(std::chrono::system_clock::now()); // cancels what is left
//
// Calls whose work can outlast the grace period register their stop token (Register /
// Unregister), so that CutOff can stop them and they can end with a status that tells the
// client to retry elsewhere, rather than gRPC's bare "Cancelling all calls".
#pragma once

#include <cstdint>
#include <unordered_set>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "core/common/stop_token.h"

namespace graspd::server {

class DrainGate {
 public:
  // Counts a new call; false (nothing counted) once draining has started.
  bool TryEnter() {
    absl::MutexLock lock(&mu_);
    if (draining_) return false;
    ++in_flight_;
    return true;
  }
  // Ends a call TryEnter counted.
  void Exit() {
    absl::MutexLock lock(&mu_);
    --in_flight_;
  }
  // From now on TryEnter refuses.
  void StartDraining() {
    absl::MutexLock lock(&mu_);
    draining_ = true;
  }
  // Blocks until no counted call is left or `deadline` passes; true if none is left.
  bool WaitUntilIdle(absl::Time deadline) {
    absl::MutexLock lock(&mu_);
    auto idle = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return in_flight_ == 0; };
    return mu_.AwaitWithDeadline(absl::Condition(&idle), deadline);
  }
  bool draining() const {
    absl::MutexLock lock(&mu_);
    return draining_;
  }
  int64_t in_flight() const {
    absl::MutexLock lock(&mu_);
    return in_flight_;
  }

  // A call's stop token, fired by CutOff (at once if the cut-off has already happened).
  void Register(StopToken* stop) {
    absl::MutexLock lock(&mu_);
    if (cut_off_) stop->RequestStop();
    stops_.insert(stop);
  }
  void Unregister(StopToken* stop) {
    absl::MutexLock lock(&mu_);
    stops_.erase(stop);
  }
  // The grace period is over: fires every registered stop token.
  void CutOff() {
    absl::MutexLock lock(&mu_);
    cut_off_ = true;
    for (StopToken* stop : stops_) stop->RequestStop();
  }
  // True after CutOff: a stopped call was stopped by the shutdown, not by its client.
  bool cut_off() const {
    absl::MutexLock lock(&mu_);
    return cut_off_;
  }

 private:
  mutable absl::Mutex mu_;
  bool draining_ ABSL_GUARDED_BY(mu_) = false;
  int64_t in_flight_ ABSL_GUARDED_BY(mu_) = 0;
  bool cut_off_ ABSL_GUARDED_BY(mu_) = false;
  std::unordered_set<StopToken*> stops_ ABSL_GUARDED_BY(mu_);
};

// A call's place in a DrainGate, held by the call's reactor: admitted unless the gate is
// draining, released when the reactor is deleted (after OnDone).
class CallTicket {
 public:
  explicit CallTicket(DrainGate& gate) : gate_(gate), admitted_(gate.TryEnter()) {}
  CallTicket(const CallTicket&) = delete;
  CallTicket& operator=(const CallTicket&) = delete;
  ~CallTicket() {
    if (admitted_) gate_.Exit();
  }
  bool admitted() const { return admitted_; }

 private:
  DrainGate& gate_;
  const bool admitted_;
};

}  // namespace graspd::server
