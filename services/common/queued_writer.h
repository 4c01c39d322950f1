// A server-streaming reactor (gRPC callback API) that writes queued
// messages one at a time, for streams fed by another thread: the world's
// frames to perception, perception's results to an agent.
//
// The queue changes under the writer's own lock. Queue() and End() say
// whether their caller must start the next operation (StartNext(),
// FinishNow()); the caller does so after releasing its own locks, since
// gRPC may run a reaction (and OnDone, which the subclass defines to
// unregister and delete the writer) on the calling thread. Until that
// operation is started the writer cannot reach OnDone, so it is safe to
// use after the caller's lock is released.
#ifndef SIMCOV_SERVICES_COMMON_QUEUED_WRITER_H_
#define SIMCOV_SERVICES_COMMON_QUEUED_WRITER_H_

#include <grpcpp/grpcpp.h>

#include <deque>
#include <memory>
#include <mutex>
#include <vector>

namespace simcov::rpc {

template <class T>
class QueuedWriter : public grpc::ServerWriteReactor<T> {
 public:
  using Ptr = std::shared_ptr<const T>;

  // Adds `messages`; true when the caller must call StartNext().
  bool Queue(const std::vector<Ptr>& messages) {
    std::lock_guard<std::mutex> lock(mu_);
    if (finished_ || ending_) return false;
    queue_.insert(queue_.end(), messages.begin(), messages.end());
    return TakeNextLocked();
  }
  void StartNext() { this->StartWrite(current_.get()); }

  // Ends the stream with `status` after the write in flight (what is still
  // queued is dropped); true when the caller must call FinishNow().
  bool End(grpc::Status status) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!ending_) end_status_ = std::move(status);
    ending_ = true;
    return FinishIfIdleLocked();
  }
  void FinishNow() { this->Finish(end_status_); }

  void OnWriteDone(bool ok) override {
    bool start = false, finish = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      writing_ = false;
      current_.reset();
      if (!ok) cancelled_ = true;
      finish = FinishIfIdleLocked();
      if (!finish) start = TakeNextLocked();
    }
    if (start) StartNext();
    if (finish) FinishNow();
  }

  void OnCancel() override {
    bool finish = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      cancelled_ = true;
      finish = FinishIfIdleLocked();
    }
    if (finish) FinishNow();
  }

 private:
  bool TakeNextLocked() {
    if (writing_ || finished_ || queue_.empty()) return false;
    writing_ = true;
    current_ = std::move(queue_.front());
    queue_.pop_front();
    return true;
  }
  bool FinishIfIdleLocked() {
    if (writing_ || finished_ || !(cancelled_ || ending_)) return false;
    finished_ = true;
    if (!ending_) end_status_ = grpc::Status::CANCELLED;
    return true;
  }

  std::mutex mu_;
  std::deque<Ptr> queue_;
  Ptr current_;  // the message being written; only its writer touches it
  bool writing_ = false;
  bool cancelled_ = false;
  bool ending_ = false;
  bool finished_ = false;
  grpc::Status end_status_;
};

}  // namespace simcov::rpc

#endif  // SIMCOV_SERVICES_COMMON_QUEUED_WRITER_H_
