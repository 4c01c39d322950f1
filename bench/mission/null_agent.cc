// A drone agent that takes no decision: the floor of the lockstep protocol.
//
// bench_mission --null-agents runs `simcov run` with this binary in place of
// simcov-agent. It speaks the agent's protocol exactly as the real runner
// does, per tick: read the Observation, write an empty `Up` (position
// only), write a hold command, read the `Down`. With
// SIMCOV_NULL_AGENT=perceive it also subscribes to the results of its
// frames (Perception.Subscribe) and reads each one at the tick after its
// frame, as the real agent does. What simcov run then measures is what the
// world, the broker, perception and the messages cost when the agents do
// nothing else.
//
// Flags: those simcov run passes to simcov-agent; it reads --id, --world,
// --broker, --perception and --report, and ignores the rest.
#include <grpcpp/grpcpp.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <string>

#include "absl/strings/numbers.h"
#include "services/common/client.h"
#include "services/common/server.h"
#include "simcov/v1/broker.grpc.pb.h"
#include "simcov/v1/perception.grpc.pb.h"
#include "simcov/v1/world.grpc.pb.h"

namespace {

namespace v1 = simcov::v1;

int Fail(const std::string& why) {
  std::fprintf(stderr, "null agent: %s\n", why.c_str());
  return 1;
}

void WriteReport(const std::string& path, uint32_t id, double end_s) {
  if (path.empty()) return;
  std::ofstream out(path);
  out << "{\"drone\": " << id << ", \"end_s\": " << end_s
      << ", \"role_intervals\": [], \"objects\": []}\n";
}

}  // namespace

int main(int argc, char** argv) {
  simcov::rpc::SetUpProcess();
  std::map<std::string, std::string> flags;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strncmp(argv[i], "--", 2) == 0 &&
        std::strncmp(argv[i + 1], "--", 2) != 0) {
      flags[argv[i]] = argv[i + 1];
      ++i;
    }
  }
  uint32_t id = 0;
  if (!absl::SimpleAtoi(flags["--id"], &id) || id == 0) {
    return Fail("--id must be a drone id >= 1, got '" + flags["--id"] + "'");
  }
  for (const char* name : {"--world", "--broker", "--perception"}) {
    if (flags[name].empty()) return Fail(std::string(name) + " is required");
  }
  const char* mode = std::getenv("SIMCOV_NULL_AGENT");
  const bool perceive = mode != nullptr && std::string(mode) == "perceive";

  auto world =
      v1::WorldDrive::NewStub(simcov::rpc::MakeChannel(flags["--world"]));
  auto broker =
      v1::Broker::NewStub(simcov::rpc::MakeChannel(flags["--broker"]));
  auto perception =
      v1::Perception::NewStub(simcov::rpc::MakeChannel(flags["--perception"]));

  grpc::ClientContext drive_context, broker_context, perception_context;
  std::unique_ptr<grpc::ClientReader<v1::PerceiveReply>> results;
  if (perceive) {
    v1::SubscribeRequest request;
    request.set_drone_id(id);
    request.set_max_points_per_detection(64);
    results = perception->Subscribe(&perception_context, request);
    v1::PerceiveReply first;
    if (!results->Read(&first) || !first.subscribed()) {
      return Fail("perception did not confirm the subscription");
    }
  }
  auto drive = world->Drive(&drive_context);
  v1::DriveCommand join;
  join.set_drone_id(id);
  if (!drive->Write(join)) return Fail("world Drive stream closed at join");
  auto peers = broker->Connect(&broker_context);

  bool result_due = false;  // a frame was rendered at the last tick
  bool first = true;
  double end_s = 0;
  while (true) {
    v1::Observation obs;
    if (!drive->Read(&obs)) break;
    end_s = obs.sim_time_s();
    if (result_due) {  // the last frame's result is due at this tick
      v1::PerceiveReply reply;
      if (!results->Read(&reply)) return Fail("perception stream closed");
      result_due = false;
    }
    if (obs.mission_over() || obs.state().status() == v1::DRONE_STATUS_FAILED) {
      v1::Up up;
      if (first) up.mutable_hello()->set_drone_id(id);
      up.set_tick(static_cast<int64_t>(obs.tick()));
      up.set_leaving(true);
      peers->Write(up);
      peers->WritesDone();
      peers->Finish();
      drive->WritesDone();
      drive->Finish();
      if (results) {
        perception_context.TryCancel();
        v1::PerceiveReply rest;
        while (results->Read(&rest)) {
        }
        results->Finish();
      }
      break;
    }
    result_due = perceive && obs.frame_ready();
    v1::Up up;
    if (first) up.mutable_hello()->set_drone_id(id);
    up.set_tick(static_cast<int64_t>(obs.tick()));
    *up.mutable_position() = obs.state().position();
    if (!peers->Write(up)) return Fail("broker stream closed");
    v1::DriveCommand command;
    command.set_drone_id(id);
    command.set_tick(obs.tick());
    command.mutable_hold();
    command.set_camera_pitch(0);
    if (!drive->Write(command)) return Fail("world Drive stream closed");
    v1::Down down;
    if (!peers->Read(&down)) return Fail("broker stream closed");
    first = false;
  }
  WriteReport(flags["--report"], id, end_s);
  return 0;
}
