// gRPC face of the broker: one Connect stream per agent over a Relay.
// Connect uses gRPC's callback API: when the last member's submission
// completes a tick, that callback writes every member's deliveries, with
// no thread parked per stream (a thread per stream cost several futex
// hand-offs per message).
#ifndef SIMCOV_SERVICES_BROKER_RPC_BROKER_SERVICE_H_
#define SIMCOV_SERVICES_BROKER_RPC_BROKER_SERVICE_H_

#include <memory>
#include <mutex>
#include <set>
#include <vector>

#include "services/broker/core/channel.h"
#include "simcov/v1/broker.grpc.pb.h"

namespace simcov::broker {

class BrokerServiceImpl final
    : public v1::Broker::WithCallbackMethod_Connect<v1::Broker::Service> {
 public:
  // REQUIRES: config.Validate() is OK.
  explicit BrokerServiceImpl(ChannelConfig config);

  grpc::ServerBidiReactor<v1::Up, v1::Down>* Connect(
      grpc::CallbackServerContext* context) override;
  grpc::Status GetCounters(grpc::ServerContext* context,
                           const v1::CountersRequest* request,
                           v1::Counters* response) override;
  grpc::Status Configure(grpc::ServerContext* context,
                         const v1::ChannelConfig* request,
                         v1::ChannelConfig* response) override;

  // Ends every stream (server shutdown).
  void Shutdown();

 private:
  using Payload = std::shared_ptr<const v1::Envelope>;
  class Stream;
  enum class Op { kRead, kWrite, kFinish };
  // A gRPC operation to start on a stream once the lock is released.
  struct Action {
    Stream* stream;
    Op op;
    grpc::Status status;  // kFinish
  };
  using Actions = std::vector<Action>;

  // Sends the deliveries of every stream waiting at a completed tick, in
  // drone order.
  void DispatchLocked(Actions& actions);

  std::mutex mu_;
  Relay<Payload> relay_;
  std::set<Stream*> streams_;  // live streams
  bool shutting_down_ = false;
};

ChannelConfig FromProto(const v1::ChannelConfig& proto);
v1::ChannelConfig ToProto(const ChannelConfig& config);

}  // namespace simcov::broker

#endif  // SIMCOV_SERVICES_BROKER_RPC_BROKER_SERVICE_H_
