// Plan: a server stream of LevelUpdates (and BestUpdates, BoundUpdates) ending in the
// PlanResult. The reactor checks what it can without the mesh, hands the PlanJob to the pool
// (server/plan_pipeline.h runs it there) and streams what the pipeline reports: one write in
// flight, a bounded queue behind it.
#include <algorithm>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "server/plan_pipeline.h"
#include "server/proto_conversions.h"
#include "server/rpc/service_context.h"

namespace graspd::server {
namespace {

class PlanReactor;

// What a Plan's reactor (gRPC threads) and its worker share. The reactor may be deleted
// (OnDone) while the worker still runs; the worker only ever talks to this object, which
// forwards to the reactor while it exists. Thread-safe.
class PlanStream final : public PlanObserver {
 public:
  PlanStream(PlanReactor* reactor, ServiceContext& service, std::string request_id)
      : service_(service), start_(ServiceClock::now()), reactor_(reactor) {
    log_.rpc = "Plan";
    log_.request_id = std::move(request_id);
    service_.drain.Register(&stop_);
  }
  ~PlanStream() override { service_.drain.Unregister(&stop_); }

  StopToken& stop() { return stop_; }

  // Worker side: queues one intermediate update; never waits for the network. Beyond
  // options().stream_queue queued messages (a client reading slower than the solver writes),
  // an update replaces the queued one of the same run and kind (the newest per run is kept)
  // instead of queuing behind it. False if the stream is gone or cancelled (the message is
  // dropped). A client that stops reading altogether is reaped by keepalive (graspd's
  // --keepalive_seconds and --keepalive_timeout_seconds), which cancels the call.
  bool PushUpdate(v1::PlanResponse message) {
    const size_t capacity = std::max<size_t>(1, service_.options.stream_queue);
    {
      absl::MutexLock lock(&mu_);
      if (cancelled_ || reactor_ == nullptr) return false;
      const int64_t key = CoalescingKey(message);
      if (queue_.size() >= capacity) {
        const auto it = newest_of_key_.find(key);
        if (it != newest_of_key_.end() && it->second >= popped_) {
          queue_[it->second - popped_] = std::move(message);
          ++coalesced_;
          return true;  // the write in flight pumps the queue on when it completes
        }
      }
      newest_of_key_[key] = popped_ + queue_.size();
      queue_.push_back(std::move(message));
    }
    Pump();
    return true;
  }

  void OnUpdate(v1::PlanResponse message) override { PushUpdate(std::move(message)); }

  // Worker (or constructor) side, exactly once: the outcome. With OK, `last` is sent after
  // every queued update; otherwise queued updates are dropped and `status` ends the call.
  void Complete(const grpc::Status& status, std::optional<v1::PlanResponse> last) {
    {
      absl::MutexLock lock(&mu_);
      if (status.ok() && last.has_value()) {
        queue_.push_back(std::move(*last));
      } else if (!status.ok()) {
        queue_.clear();
      }
      final_status_ = status;
      worker_done_ = true;
    }
    Pump();
  }

  // What the request's log line says, filled in as the request goes.
  void SetMeshId(const std::string& id) override {
    absl::MutexLock lock(&mu_);
    log_.mesh_id = id;
  }
  void SetParamsDigest(std::string digest) {
    absl::MutexLock lock(&mu_);
    log_.params_digest = std::move(digest);
  }
  void AddLogField(std::string key, std::string value) override {
    absl::MutexLock lock(&mu_);
    log_.fields.emplace_back(std::move(key), std::move(value));
  }

  // Reactor side.
  void OnWriteDone(bool ok) {
    {
      absl::MutexLock lock(&mu_);
      writing_ = false;
      if (!ok) {  // the stream broke: nobody is reading any more
        cancelled_ = true;
        stop_.RequestStop();
      }
    }
    Pump();
  }
  void OnCancel() {
    {
      absl::MutexLock lock(&mu_);
      cancelled_ = true;
      stop_.RequestStop();
    }
    Pump();
  }
  void OnDone() {
    absl::MutexLock lock(&mu_);
    reactor_ = nullptr;
    cancelled_ = true;
    stop_.RequestStop();
  }

 private:
  // Starts the next write, or Finish, if nothing is in flight. Never holds mu_ while calling
  // into gRPC. The reactor cannot be deleted while a write is in flight or before Finish.
  void Pump();

  // Updates with the same key replace each other in a full queue: per run and kind (the
  // certificate's bound is one sequence).
  static int64_t CoalescingKey(const v1::PlanResponse& message) {
    const int64_t kind = message.update_case();  // a field number, < 256
    if (kind == v1::PlanResponse::kLevelUpdate) {
      return (static_cast<int64_t>(message.level_update().run()) << 8) | kind;
    }
    return kind;
  }

  ServiceContext& service_;
  const ServiceClock::time_point start_;
  StopToken stop_;

  absl::Mutex mu_;
  PlanReactor* reactor_ ABSL_GUARDED_BY(mu_);
  std::deque<v1::PlanResponse> queue_ ABSL_GUARDED_BY(mu_);
  // Where the newest queued update of each coalescing key is: its index counted from the first
  // message ever queued (popped_ + position in queue_); stale once popped.
  absl::flat_hash_map<int64_t, size_t> newest_of_key_ ABSL_GUARDED_BY(mu_);
  size_t popped_ ABSL_GUARDED_BY(mu_) = 0;      // messages taken off the front of queue_
  int64_t coalesced_ ABSL_GUARDED_BY(mu_) = 0;  // updates that replaced a queued one
  v1::PlanResponse in_flight_;                  // owned by the write in flight (writing_)
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool finish_called_ ABSL_GUARDED_BY(mu_) = false;
  bool cancelled_ ABSL_GUARDED_BY(mu_) = false;
  bool worker_done_ ABSL_GUARDED_BY(mu_) = false;
  int64_t writes_ ABSL_GUARDED_BY(mu_) = 0;  // messages handed to gRPC
  grpc::Status final_status_ ABSL_GUARDED_BY(mu_);
  RequestLog log_ ABSL_GUARDED_BY(mu_);
};

// On a pool worker: the pipeline, then its outcome to the stream.
void RunPlanOnWorker(ServiceContext& service, PlanStream& stream, PlanJob& job);

class PlanReactor final : public grpc::ServerWriteReactor<v1::PlanResponse> {
 public:
  PlanReactor(ServiceContext& service, grpc::CallbackServerContext* context,
              const v1::PlanRequest& request)
      : ticket_(service.drain),
        stream_(std::make_shared<PlanStream>(this, service, TakeRequestId(*context))) {
    grpc::Status status = Authenticate(service, *context);
    if (status.ok()) {
      status = ticket_.admitted() ? Guarded([&] { return Start(service, *context, request); })
                                  : ToGrpcStatus(DrainingStatus());
    }
    if (!status.ok()) stream_->Complete(status, std::nullopt);
  }

  void OnWriteDone(bool ok) override { stream_->OnWriteDone(ok); }
  void OnCancel() override { stream_->OnCancel(); }
  void OnDone() override {
    stream_->OnDone();
    delete this;
  }

 private:
  grpc::Status Start(ServiceContext& service, const grpc::CallbackServerContext& context,
                     const v1::PlanRequest& request) {
    PlanJob job;
    // Everything checkable without the mesh first: a client must not upload a mesh only to
    // be told that a parameter is wrong.
    absl::StatusOr<SolverParameters> params = SolverParametersFromProto(request.parameters());
    if (!params.ok()) return ToGrpcStatus(params.status());
    job.params = *params;
    const int restarts = request.has_restarts() ? request.restarts() : 1;
    if (restarts < 1 || restarts > service.options.max_restarts) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              absl::StrCat("restarts = ", restarts, " is out of range: it must be from 1 to ",
                           service.options.max_restarts)};
    }
    absl::StatusOr<InitMethod> init =
        InitMethodFromProto(request.init_method(), request.initial_faces_size() > 0);
    if (!init.ok()) return ToGrpcStatus(init.status());
    job.restart_options.init = *init;
    if (request.has_budget()) {
      absl::StatusOr<PlanBudget> budget = PlanBudgetFromProto(request.budget());
      if (!budget.ok()) return ToGrpcStatus(budget.status());
      job.budget = *budget;
      const absl::Status starts = CheckBudgetStarts(*init, restarts);
      if (!starts.ok()) return ToGrpcStatus(starts);
    }
    if (request.has_certify()) {
      absl::StatusOr<CertifyBudget> certify = CertifyBudgetFromProto(request.certify());
      if (!certify.ok()) return ToGrpcStatus(certify.status());
      job.certify = *certify;
    }
    if (request.initial_faces_size() > 0 && job.restart_options.init != InitMethod::kGiven) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "initial_faces is only used with INIT_METHOD_GIVEN: leave init_method unset (or "
              "GIVEN) to start from them, or send no initial_faces"};
    }
    job.restart_options.seed = request.seed();
    job.restart_options.restarts = restarts;
    job.restart_options.initial_faces.assign(request.initial_faces().begin(),
                                             request.initial_faces().end());
    switch (request.mesh_case()) {
      case v1::PlanRequest::kMeshId: {
        stream_->SetMeshId(request.mesh_id());
        const absl::Status id_status = CheckMeshId("mesh_id", request.mesh_id());
        if (!id_status.ok()) return ToGrpcStatus(id_status);
        job.record = service.meshes.Get(request.mesh_id());
        if (job.record != nullptr) {
          stream_->AddLogField("load", "cached");
        } else if (service.meshes.options().shared != nullptr) {
          job.fetch_mesh_id = request.mesh_id();
        } else {
          return ToGrpcStatus(MeshNotFound(request.mesh_id()));
        }
        break;
      }
      case v1::PlanRequest::kInlineMesh:
        if (request.inline_mesh().data().size() > service.options.max_inline_bytes) {
          return {grpc::StatusCode::RESOURCE_EXHAUSTED,
                  absl::StrCat("the inline mesh has ", request.inline_mesh().data().size(),
                               " bytes, more than this server's inline limit of ",
                               service.options.max_inline_bytes,
                               " bytes: upload it with UploadMesh and plan by mesh_id")};
        }
        {
          absl::StatusOr<MeshFormat> format = MeshFormatFromProto(
              request.inline_mesh().format(), request.inline_mesh().file_name());
          if (!format.ok()) return ToGrpcStatus(format.status());
          job.inline_data = request.inline_mesh().data();
          service.stats.RecordMeshBytesReceived(static_cast<int64_t>(job.inline_data.size()));
          job.inline_format = *format;
          if (!request.inline_mesh().file_name().empty()) {
            stream_->AddLogField("file", request.inline_mesh().file_name());
          }
          break;
        }
      default:
        return {grpc::StatusCode::INVALID_ARGUMENT,
                "PlanRequest names no mesh: set mesh_id or inline_mesh"};
    }
    job.restart_options.stop = &stream_->stop();
    stream_->SetParamsDigest(
        PlanParamsDigest(job.params, job.restart_options, job.budget, job.certify));
    stream_->AddLogField("restarts", absl::StrCat(restarts));
    if (job.budget.active()) {
      stream_->AddLogField("budget",
                           absl::StrCat(job.budget.seconds, "s/", job.budget.evaluations, "evals"));
    }
    if (job.certify.has_value()) {
      stream_->AddLogField("certify",
                           absl::StrCat(job.certify->seconds, "s/", job.certify->nodes, "nodes"));
    }
    CopyDeadline(context, &stream_->stop());
    job.submitted = ServiceClock::now();
    auto shared_job = std::make_shared<PlanJob>(std::move(job));
    return ToGrpcStatus(service.pool.TrySubmit([&service, stream = stream_, shared_job] {
      RunPlanOnWorker(service, *stream, *shared_job);
    }));
  }

  friend class PlanStream;
  CallTicket ticket_;
  std::shared_ptr<PlanStream> stream_;
};

void PlanStream::Pump() {
  enum class Action { kNone, kWrite, kFinish } action = Action::kNone;
  PlanReactor* reactor = nullptr;
  grpc::Status status;
  RequestLog log;
  {
    absl::MutexLock lock(&mu_);
    if (reactor_ == nullptr || finish_called_ || writing_) return;
    reactor = reactor_;
    if (cancelled_) {
      finish_called_ = true;
      status = ToGrpcStatus(StoppedStatus(stop_, service_.drain));
      action = Action::kFinish;
    } else if (!queue_.empty()) {
      in_flight_ = std::move(queue_.front());
      queue_.pop_front();
      ++popped_;
      if (queue_.empty()) newest_of_key_.clear();  // every entry is stale
      writing_ = true;
      ++writes_;
      action = Action::kWrite;
    } else if (worker_done_) {
      finish_called_ = true;
      status = final_status_;
      action = Action::kFinish;
    }
    if (action == Action::kFinish) {
      log = log_;
      log.fields.emplace_back("messages", absl::StrCat(writes_));
      if (coalesced_ > 0) log.fields.emplace_back("coalesced", absl::StrCat(coalesced_));
    }
  }
  if (action == Action::kWrite) {
    reactor->StartWrite(&in_flight_);
  } else if (action == Action::kFinish) {
    LogRequest(service_, std::move(log), status, start_);
    reactor->Finish(status);
  }
}

void RunPlanOnWorker(ServiceContext& service, PlanStream& stream, PlanJob& job) {
  absl::StatusOr<v1::PlanResponse> answer =
      RunPlan(service.plan_services(), job, stream.stop(), stream);
  WorkerPool::ReleaseCurrentWorker();  // the work is done; only the answer is left to send
  if (answer.ok()) {
    stream.Complete(grpc::Status::OK, std::move(*answer));
  } else {
    stream.Complete(ToGrpcStatus(answer.status()), std::nullopt);
  }
}

}  // namespace

grpc::ServerWriteReactor<v1::PlanResponse>* NewPlanReactor(ServiceContext& service,
                                                           grpc::CallbackServerContext* context,
                                                           const v1::PlanRequest& request) {
  return new PlanReactor(service, context, request);
}

}  // namespace graspd::server
