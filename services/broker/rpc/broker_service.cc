#include "services/broker/rpc/broker_service.h"

#include <spdlog/spdlog.h>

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

BrokerServiceImpl::BrokerServiceImpl(ChannelConfig config) : relay_(config) {}

void BrokerServiceImpl::Shutdown() {
  std::lock_guard<std::mutex> lock(mu_);
  shutting_down_ = true;
  changed_.notify_all();
}

grpc::Status BrokerServiceImpl::Connect(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<v1::Down, v1::Up>* stream) {
  return rpc::Guard("Broker.Connect",
                    [&] { return RunStream(context, stream); });
}

absl::Status BrokerServiceImpl::RunStream(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<v1::Down, v1::Up>* stream) {
  v1::Up up;
  if (!stream->Read(&up)) return absl::OkStatus();
  if (!up.has_hello()) {
    return absl::InvalidArgumentError(
        "up.hello must be set in the first message of a stream");
  }
  const DroneId drone = up.hello().drone_id();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (absl::Status s = relay_.Join(drone, up.tick()); !s.ok()) return s;
  }
  spdlog::debug("drone {} connected at tick {}", drone, up.tick());

  auto leave = [&] {
    std::lock_guard<std::mutex> lock(mu_);
    relay_.Leave(drone);
    changed_.notify_all();
  };
  while (true) {
    std::vector<Relay<Payload>::Item> items;
    items.reserve(up.outgoing_size());
    for (v1::Envelope& envelope : *up.mutable_outgoing()) {
      Relay<Payload>::Item item;
      item.header =
          Header{envelope.from(), envelope.to(), envelope.sent_tick(),
                 envelope.seq(), static_cast<int>(envelope.payload_case())};
      if (envelope.payload_case() == v1::Envelope::PAYLOAD_NOT_SET) {
        leave();
        return absl::InvalidArgumentError(
            absl::StrCat("envelope.payload must be set (drone ", drone,
                         ", seq ", envelope.seq(), ")"));
      }
      item.payload = std::make_shared<const v1::Envelope>(std::move(envelope));
      items.push_back(std::move(item));
    }
    const int64_t tick = up.tick();
    v1::Down down;
    {
      std::unique_lock<std::mutex> lock(mu_);
      absl::Status s = relay_.Submit(
          drone, tick, std::move(items),
          geo::Vec3(up.position().x(), up.position().y(), up.position().z()));
      if (!s.ok() || up.leaving()) {
        relay_.Leave(drone);
        changed_.notify_all();
        return s;
      }
      // Only the last submission of a tick completes it; waking every
      // stream on each submission costs a futex storm per tick.
      if (relay_.Complete(tick)) changed_.notify_all();
      changed_.wait(lock, [&] {
        return shutting_down_ || context->IsCancelled() ||
               relay_.Complete(tick);
      });
      if (shutting_down_ || context->IsCancelled()) {
        relay_.Leave(drone);
        changed_.notify_all();
        return absl::CancelledError("broker is shutting down");
      }
      down.set_tick(tick + 1);
      for (auto& item : relay_.Deliver(drone, tick + 1)) {
        *down.add_incoming() = *item.payload;
      }
    }
    if (!stream->Write(down) || !stream->Read(&up)) {
      leave();
      spdlog::debug("drone {} disconnected after tick {}", drone, tick);
      return absl::OkStatus();
    }
  }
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
