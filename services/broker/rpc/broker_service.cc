#include "services/broker/rpc/broker_service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <vector>

#include "absl/strings/str_cat.h"
#include "services/common/status.h"

namespace simcov::broker {

ChannelConfig FromProto(const v1::ChannelConfig& proto) {
  ChannelConfig config;
  config.latency_ticks = static_cast<int>(proto.latency_ticks());
  config.loss_probability = proto.loss_probability();
  config.comm_range_m = proto.comm_range_m();
  config.seed = proto.seed();
  config.expected_agents = static_cast<int>(proto.expected_agents());
  return config;
}

v1::ChannelConfig ToProto(const ChannelConfig& config) {
  v1::ChannelConfig proto;
  proto.set_latency_ticks(config.latency_ticks);
  proto.set_loss_probability(config.loss_probability);
  proto.set_comm_range_m(config.comm_range_m);
  proto.set_seed(config.seed);
  proto.set_expected_agents(config.expected_agents);
  return proto;
}

// One agent's stream: reading its next Up, waiting for its tick to
// complete, writing its Down, or finished. State changes under the
// service's lock; the gRPC operations they call for are started after it is
// released (Actions), and only by the party that made the change, so that
// no operation starts on a finished stream.
class BrokerServiceImpl::Stream final
    : public grpc::ServerBidiReactor<v1::Up, v1::Down> {
 public:
  enum class State { kReading, kWaiting, kWriting, kFinished };

  explicit Stream(BrokerServiceImpl* service) : service_(service) {
    Actions actions;
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      service_->streams_.insert(this);
      if (service_->shutting_down_) {
        EndLocked(absl::CancelledError("broker is shutting down"), actions);
      } else {
        actions.push_back({this, Op::kRead, {}});
      }
    }
    Run(actions);
  }

  void OnReadDone(bool ok) override {
    Actions actions;
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      ReadDoneLocked(ok, actions);
    }
    Run(actions);
  }

  void OnWriteDone(bool ok) override {
    Actions actions;
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      if (!ok || cancelled_ || service_->shutting_down_) {
        if (joined_) {
          spdlog::debug("drone {} disconnected after tick {}", drone_,
                        last_tick_);
        }
        EndLocked(absl::CancelledError("stream closed"), actions);
      } else {
        state_ = State::kReading;
        actions.push_back({this, Op::kRead, {}});
      }
    }
    Run(actions);
  }

  // An outstanding read or write fails on its own; a stream waiting for
  // its tick has none, so it is ended here.
  void OnCancel() override {
    Actions actions;
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      cancelled_ = true;
      if (state_ == State::kWaiting) {
        EndLocked(absl::CancelledError("stream cancelled"), actions);
      }
    }
    Run(actions);
  }

  void OnDone() override {
    {
      std::lock_guard<std::mutex> lock(service_->mu_);
      service_->streams_.erase(this);
    }
    delete this;
  }

  State state() const { return state_; }
  int64_t waiting_tick() const { return last_tick_; }
  DroneId drone() const { return drone_; }

  // The tick it waits for is complete: its deliveries go out.
  void WriteLocked(Actions& actions) {
    state_ = State::kWriting;
    down_.Clear();
    down_.set_tick(last_tick_ + 1);
    for (auto& item : service_->relay_.Deliver(drone_, last_tick_ + 1)) {
      *down_.add_incoming() = *item.payload;
    }
    actions.push_back({this, Op::kWrite, {}});
  }

  // Leaves the relay and finishes with `status`; streams whose tick this
  // completes get their deliveries.
  void EndLocked(const absl::Status& status, Actions& actions) {
    if (state_ == State::kFinished) return;
    state_ = State::kFinished;
    if (joined_) service_->relay_.Leave(drone_);
    actions.push_back({this, Op::kFinish, rpc::ToGrpcStatus(status)});
    service_->DispatchLocked(actions);
  }

  static void Run(const Actions& actions) {
    for (const Action& a : actions) {
      switch (a.op) {
        case Op::kRead:
          a.stream->StartRead(&a.stream->up_);
          break;
        case Op::kWrite:
          a.stream->StartWrite(&a.stream->down_);
          break;
        case Op::kFinish:
          a.stream->Finish(a.status);
          break;
      }
    }
  }

 private:
  void ReadDoneLocked(bool ok, Actions& actions) {
    if (!ok || service_->shutting_down_) {  // the agent closed its side
      if (joined_) {
        spdlog::debug("drone {} disconnected after tick {}", drone_,
                      last_tick_);
      }
      EndLocked(ok ? absl::CancelledError("broker is shutting down")
                   : absl::OkStatus(),
                actions);
      return;
    }
    if (!joined_) {
      if (!up_.has_hello()) {
        EndLocked(absl::InvalidArgumentError(
                      "up.hello must be set in the first message of a stream"),
                  actions);
        return;
      }
      drone_ = up_.hello().drone_id();
      if (absl::Status s = service_->relay_.Join(drone_, up_.tick()); !s.ok()) {
        EndLocked(s, actions);
        return;
      }
      joined_ = true;
      spdlog::debug("drone {} connected at tick {}", drone_, up_.tick());
    }
    std::vector<Relay<Payload>::Item> items;
    items.reserve(up_.outgoing_size());
    for (v1::Envelope& envelope : *up_.mutable_outgoing()) {
      if (envelope.payload_case() == v1::Envelope::PAYLOAD_NOT_SET) {
        EndLocked(absl::InvalidArgumentError(
                      absl::StrCat("envelope.payload must be set (drone ",
                                   drone_, ", seq ", envelope.seq(), ")")),
                  actions);
        return;
      }
      Relay<Payload>::Item item;
      item.header =
          Header{envelope.from(), envelope.to(), envelope.sent_tick(),
                 envelope.seq(), static_cast<int>(envelope.payload_case())};
      item.payload = std::make_shared<const v1::Envelope>(std::move(envelope));
      items.push_back(std::move(item));
    }
    const int64_t tick = up_.tick();
    absl::Status s = service_->relay_.Submit(
        drone_, tick, std::move(items),
        geo::Vec3(up_.position().x(), up_.position().y(), up_.position().z()));
    if (!s.ok() || up_.leaving()) {
      EndLocked(s, actions);
      return;
    }
    last_tick_ = tick;
    state_ = State::kWaiting;
    service_->DispatchLocked(actions);
  }

  BrokerServiceImpl* service_;
  v1::Up up_;
  v1::Down down_;
  DroneId drone_ = 0;
  bool joined_ = false;
  bool cancelled_ = false;
  State state_ = State::kReading;
  int64_t last_tick_ = -1;  // the tick last submitted
};

BrokerServiceImpl::BrokerServiceImpl(ChannelConfig config) : relay_(config) {}

void BrokerServiceImpl::Shutdown() {
  Actions actions;
  {
    std::lock_guard<std::mutex> lock(mu_);
    shutting_down_ = true;
    // Reading and writing streams end when their operation completes.
    for (Stream* stream : streams_) {
      if (stream->state() == Stream::State::kWaiting) {
        stream->EndLocked(absl::CancelledError("broker is shutting down"),
                          actions);
      }
    }
  }
  Stream::Run(actions);
}

grpc::ServerBidiReactor<v1::Up, v1::Down>* BrokerServiceImpl::Connect(
    grpc::CallbackServerContext*) {
  return new Stream(this);
}

void BrokerServiceImpl::DispatchLocked(Actions& actions) {
  std::vector<Stream*> due;
  for (Stream* stream : streams_) {
    if (stream->state() == Stream::State::kWaiting &&
        relay_.Complete(stream->waiting_tick())) {
      due.push_back(stream);
    }
  }
  std::sort(due.begin(), due.end(), [](const Stream* a, const Stream* b) {
    return a->drone() < b->drone();
  });
  for (Stream* stream : due) stream->WriteLocked(actions);
}

grpc::Status BrokerServiceImpl::GetCounters(grpc::ServerContext*,
                                            const v1::CountersRequest*,
                                            v1::Counters* response) {
  return rpc::Guard("Broker.GetCounters", [&] {
    std::lock_guard<std::mutex> lock(mu_);
    response->set_sent(relay_.sent());
    response->set_delivered(relay_.delivered());
    response->set_dropped(relay_.dropped());
    for (const auto& [type, count] : relay_.by_type()) {
      const auto* field = v1::Envelope::descriptor()->FindFieldByNumber(type);
      v1::TypeCounters* out = response->add_by_type();
      out->set_type(field ? field->name() : absl::StrCat("type_", type));
      out->set_sent(count.sent);
      out->set_delivered(count.delivered);
      out->set_dropped(count.dropped);
    }
    return absl::OkStatus();
  });
}

grpc::Status BrokerServiceImpl::Configure(grpc::ServerContext*,
                                          const v1::ChannelConfig* request,
                                          v1::ChannelConfig* response) {
  return rpc::Guard("Broker.Configure", [&]() -> absl::Status {
    ChannelConfig config = FromProto(*request);
    if (absl::Status s = config.Validate(); !s.ok()) return s;
    std::lock_guard<std::mutex> lock(mu_);
    if (relay_.member_count() > 0) {
      return absl::FailedPreconditionError(
          absl::StrCat("cannot reconfigure while ", relay_.member_count(),
                       " agents are connected"));
    }
    relay_ = Relay<Payload>(config);  // also resets the counters
    *response = ToProto(relay_.config());
    return absl::OkStatus();
  });
}

}  // namespace simcov::broker
