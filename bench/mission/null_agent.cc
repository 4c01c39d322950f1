// A drone agent that takes no decision: the floor of the lockstep protocol.
//
// bench_mission --null-agents runs `simcov run` with this binary in place of
// simcov-agent. It speaks the agent's protocol exactly as the real runner
// does, per tick: read the Observation, write an empty `Up` (position
// only), write a hold command, read the `Down`. With
// SIMCOV_NULL_AGENT=perceive it also asks Perceive for every new depth frame
// on a worker thread and waits for the result at the next tick, as the real
// agent does. What simcov run then measures is what the world, the broker,
// perception and the messages cost when the agents do nothing else.
//
// Flags: those simcov run passes to simcov-agent; it reads --id, --world,
// --broker, --perception and --report, and ignores the rest.
#include <grpcpp/grpcpp.h>

#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <thread>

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

// Runs one Perceive at a time on a long-lived thread, as the real agent's
// worker does (a thread per call would cost more than the call).
class PerceiveWorker {
 public:
  PerceiveWorker(v1::Perception::Stub* stub, uint32_t id)
      : stub_(stub), id_(id), thread_([this] { Loop(); }) {}
  ~PerceiveWorker() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stopping_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  void Submit(uint64_t tick) {
    std::lock_guard<std::mutex> lock(mu_);
    tick_ = tick;
    busy_ = true;
    wake_.notify_all();
  }
  void Wait() {
    std::unique_lock<std::mutex> lock(mu_);
    wake_.wait(lock, [this] { return !busy_; });
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mu_);
    while (true) {
      wake_.wait(lock, [this] { return stopping_ || busy_; });
      if (stopping_) return;
      const uint64_t tick = tick_;
      lock.unlock();
      v1::PerceiveRequest request;
      request.set_drone_id(id_);
      request.set_tick(tick);
      request.set_max_points_per_detection(64);
      v1::PerceiveReply reply;
      grpc::ClientContext context;
      grpc::Status status = stub_->Perceive(&context, request, &reply);
      if (!status.ok()) {
        std::fprintf(stderr, "null agent %u: Perceive(tick %lu): %s\n", id_,
                     static_cast<unsigned long>(tick),
                     status.error_message().c_str());
      }
      lock.lock();
      busy_ = false;
      wake_.notify_all();
    }
  }

  v1::Perception::Stub* stub_;
  uint32_t id_;
  std::mutex mu_;
  std::condition_variable wake_;
  uint64_t tick_ = 0;
  bool busy_ = false;
  bool stopping_ = false;
  std::thread thread_;  // last: starts once the rest is initialised
};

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

  grpc::ClientContext drive_context, broker_context;
  auto drive = world->Drive(&drive_context);
  v1::DriveCommand join;
  join.set_drone_id(id);
  if (!drive->Write(join)) return Fail("world Drive stream closed at join");
  auto peers = broker->Connect(&broker_context);

  PerceiveWorker worker(perception.get(), id);
  bool first = true;
  double end_s = 0;
  while (true) {
    v1::Observation obs;
    if (!drive->Read(&obs)) break;
    end_s = obs.sim_time_s();
    worker.Wait();  // the last frame's Perceive is due at this tick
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
      break;
    }
    if (perceive && obs.frame_ready()) worker.Submit(obs.tick());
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
