// gRPC face of the broker: one Connect stream per agent over a Relay.
#ifndef SIMCOV_SERVICES_BROKER_RPC_BROKER_SERVICE_H_
#define SIMCOV_SERVICES_BROKER_RPC_BROKER_SERVICE_H_

#include <condition_variable>
#include <memory>
#include <mutex>

#include "services/broker/core/channel.h"
#include "simcov/v1/broker.grpc.pb.h"

namespace simcov::broker {

class BrokerServiceImpl final : public v1::Broker::Service {
 public:
  // REQUIRES: config.Validate() is OK.
  explicit BrokerServiceImpl(ChannelConfig config);

  grpc::Status Connect(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<v1::Down, v1::Up>* stream) override;
  grpc::Status GetCounters(grpc::ServerContext* context,
                           const v1::CountersRequest* request,
                           v1::Counters* response) override;
  grpc::Status Configure(grpc::ServerContext* context,
                         const v1::ChannelConfig* request,
                         v1::ChannelConfig* response) override;

  // Releases every stream blocked at a barrier (server shutdown).
  void Shutdown();

 private:
  using Payload = std::shared_ptr<const v1::Envelope>;
  absl::Status RunStream(grpc::ServerContext* context,
                         grpc::ServerReaderWriter<v1::Down, v1::Up>* stream);

  std::mutex mu_;
  std::condition_variable changed_;
  Relay<Payload> relay_;
  bool shutting_down_ = false;
};

ChannelConfig FromProto(const v1::ChannelConfig& proto);
v1::ChannelConfig ToProto(const ChannelConfig& config);

}  // namespace simcov::broker

#endif  // SIMCOV_SERVICES_BROKER_RPC_BROKER_SERVICE_H_
