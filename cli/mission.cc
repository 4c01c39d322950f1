#include "cli/mission.h"

#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "services/common/client.h"
#include "services/common/status.h"
#include "services/common/supervisor.h"
#include "services/dashboard/core/scene.h"
#include "simcov/v1/broker.grpc.pb.h"
#include "simcov/v1/world.grpc.pb.h"
#include "world/geometry.h"
#include "world/scenario.h"

#ifndef SIMCOV_VERSION
#define SIMCOV_VERSION "dev"
#endif

namespace simcov::cli {
namespace {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

constexpr milliseconds kCallTimeout(30000);

absl::StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    return absl::NotFoundError(
        absl::StrCat("--scenario: cannot read '", path, "'"));
  }
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

storage::Timestamp Now() {
  return std::chrono::time_point_cast<std::chrono::microseconds>(
      std::chrono::system_clock::now());
}

absl::StatusOr<storage::Role> RoleFromName(const std::string& name) {
  return storage::ParseRole(name);
}

// The services of one mission, started here or given by address.
struct Services {
  std::string world, perception, constellation, broker;
};

absl::StatusOr<Services> StartServices(const MissionOptions& o,
                                       rpc::Supervisor& supervisor) {
  Services s{o.world_address, o.perception_address, o.constellation_address,
             o.broker_address};
  auto start =
      [&](const std::string& name, const std::string& binary,
          std::vector<std::string> args) -> absl::StatusOr<std::string> {
    rpc::ChildSpec spec;
    spec.name = name;
    spec.binary = binary;
    spec.args = {"--listen", "127.0.0.1:0", "--log-level", o.log_level};
    spec.args.insert(spec.args.end(), args.begin(), args.end());
    return supervisor.Start(spec);
  };
  if (s.world.empty()) {
    auto a = start("world", "simcov-world", {});
    if (!a.ok()) return a.status();
    s.world = *a;
  }
  if (s.constellation.empty()) {
    auto a = start("constellation", "simcov-constellation", {});
    if (!a.ok()) return a.status();
    s.constellation = *a;
  }
  if (s.perception.empty()) {
    auto a = start("perception", "simcov-perception", {"--world", s.world});
    if (!a.ok()) return a.status();
    s.perception = *a;
  }
  if (s.broker.empty()) {
    auto a = start("broker", "simcov-broker", {});
    if (!a.ok()) return a.status();
    s.broker = *a;
  }
  return s;
}

// Samples every drone's pose once per simulated second from the world's
// snapshot stream, on its own thread.
class TrajectoryRecorder {
 public:
  TrajectoryRecorder(v1::WorldAdmin::Stub* admin, double tick_s)
      : thread_([this, admin, tick_s] {
          v1::WatchStateRequest request;
          request.set_every_ticks(std::max<uint32_t>(
              1, static_cast<uint32_t>(std::lround(1.0 / tick_s))));
          auto reader = admin->WatchState(&context_, request);
          v1::StateSnapshot snapshot;
          while (reader->Read(&snapshot)) {
            std::lock_guard<std::mutex> lock(mu_);
            for (const v1::DroneState& d : snapshot.drones()) {
              if (d.status() == v1::DRONE_STATUS_FAILED) continue;
              samples_.push_back(storage::TrajectorySample{
                  static_cast<int>(d.drone_id()), snapshot.sim_time_s(),
                  d.position().x(), d.position().y(), d.position().z(),
                  d.yaw()});
            }
            if (snapshot.mission_over()) break;
          }
          reader->Finish();
        }) {}
  ~TrajectoryRecorder() { Stop(); }
  void Stop() {
    if (!thread_.joinable()) return;
    context_.TryCancel();
    thread_.join();
  }
  std::vector<storage::TrajectorySample> Take() {
    Stop();
    std::lock_guard<std::mutex> lock(mu_);
    return std::move(samples_);
  }

 private:
  grpc::ClientContext context_;
  std::mutex mu_;
  std::vector<storage::TrajectorySample> samples_;
  std::thread thread_;
};

// What one agent reported at the end of its run.
struct AgentReport {
  int drone = 0;
  std::vector<storage::RoleInterval> intervals;
  struct Object {
    geo::Vec2 center_m;
    double detected_at_s = -1, ready_at_s = -1;
  };
  std::vector<Object> objects;
};

absl::StatusOr<AgentReport> ReadReport(const std::string& path, int drone) {
  std::ifstream in(path);
  if (!in) {
    return absl::NotFoundError(
        absl::StrCat("agent ", drone, " wrote no report at ", path));
  }
  AgentReport report;
  report.drone = drone;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const auto& i : j.at("role_intervals")) {
      absl::StatusOr<storage::Role> role =
          RoleFromName(i.at("role").get<std::string>());
      if (!role.ok()) return role.status();
      report.intervals.push_back(
          storage::RoleInterval{drone, *role, i.at("start_s").get<double>(),
                                i.at("end_s").get<double>()});
    }
    for (const auto& o : j.at("objects")) {
      AgentReport::Object object;
      object.center_m = geo::Vec2(o.at("center_m").at(0).get<double>(),
                                  o.at("center_m").at(1).get<double>());
      object.detected_at_s = o.at("detected_at_s").get<double>();
      object.ready_at_s = o.at("ready_at_s").get<double>();
      report.objects.push_back(object);
    }
  } catch (const nlohmann::json::exception& e) {
    return absl::DataLossError(
        absl::StrCat("agent ", drone, " report ", path, ": ", e.what()));
  }
  return report;
}

template <class Request, class Response, class Stub, class Method>
absl::StatusOr<Response> Call(Stub* stub, Method method,
                              const Request& request) {
  Response response;
  grpc::Status status = rpc::WithRetry([&] {
    grpc::ClientContext context;
    rpc::SetDeadline(context, kCallTimeout);
    return (stub->*method)(&context, request, &response);
  });
  if (!status.ok()) return rpc::FromGrpcStatus(status);
  return response;
}

}  // namespace

std::string ContentHash(const std::string& text) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return absl::StrFormat("%016x", h);
}

absl::Status MissionOptions::Validate() const {
  if (scenario_path.empty()) {
    return absl::InvalidArgumentError("--scenario is required");
  }
  if (drones < 1 || drones > 256) {
    return absl::InvalidArgumentError(
        absl::StrCat("--drones must be in 1..256, got ", drones));
  }
  if (k < 1 || k > 8) {
    return absl::InvalidArgumentError(
        absl::StrCat("--k must be in 1..8, got ", k));
  }
  if (k > drones) {
    return absl::InvalidArgumentError(
        absl::StrCat("--k must not exceed --drones (", drones, "), got ", k));
  }
  if (variant != "AD" && variant != "OB" && variant != "SB" &&
      variant != "FP") {
    return absl::InvalidArgumentError(absl::StrCat(
        "--variant must be AD, OB, SB or FP, got '", variant, "'"));
  }
  if (variant == "FP" && drones % k != 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--variant FP forms fixed teams of k: --drones must be a multiple of "
        "--k (",
        k, "), got ", drones));
  }
  if (!(loss >= 0 && loss <= 0.9)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--loss must be in [0, 0.9], got ", loss));
  }
  if (latency_ticks < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--latency-ticks must be >= 1, got ", latency_ticks));
  }
  if (!(comm_range_m >= 0) || !std::isfinite(comm_range_m)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--comm-range must be finite and >= 0, got ", comm_range_m));
  }
  if (!(max_sim_time_s > 0) || !std::isfinite(max_sim_time_s)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--max-sim-time must be finite and > 0, got ", max_sim_time_s));
  }
  if (!(realtime >= 0) || !std::isfinite(realtime)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--realtime must be >= 0, got ", realtime));
  }
  if (!(tick_s > 0 && tick_s <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--tick must be in (0, 1] seconds, got ", tick_s));
  }
  if (!(covered_fraction > 0 && covered_fraction <= 1)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--covered-fraction must be in (0, 1], got ", covered_fraction));
  }
  if (end != "covered" && end != "explored") {
    return absl::InvalidArgumentError(
        absl::StrCat("--end must be 'covered' or 'explored', got '", end, "'"));
  }
  return absl::OkStatus();
}

absl::StatusOr<storage::MissionRecord> RunMission(const MissionOptions& o) {
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  absl::StatusOr<std::string> yaml = ReadFile(o.scenario_path);
  if (!yaml.ok()) return yaml.status();

  storage::MissionRecord record;
  record.uid = storage::NewUuid();
  record.scenario_hash = ContentHash(*yaml);
  record.software_version = SIMCOV_VERSION;
  record.study = o.study;
  record.run_index = o.run_index;
  record.k = o.k;
  record.drones = o.drones;
  record.seed = o.seed;
  absl::StatusOr<storage::Variant> variant = storage::ParseVariant(o.variant);
  if (!variant.ok()) return variant.status();
  record.variant = *variant;
  record.started_at = Now();
  nlohmann::json config = {{"scenario_path", o.scenario_path},
                           {"drones", o.drones},
                           {"k", o.k},
                           {"variant", o.variant},
                           {"seed", o.seed},
                           {"loss", o.loss},
                           {"latency_ticks", o.latency_ticks},
                           {"comm_range_m", o.comm_range_m},
                           {"max_sim_time_s", o.max_sim_time_s},
                           {"realtime", o.realtime},
                           {"tick_s", o.tick_s},
                           {"covered_fraction", o.covered_fraction},
                           {"end", o.end}};
  // The scene travels with the mission so that viewers can draw it.
  absl::StatusOr<world::ScenarioSpec> spec =
      world::ParseScenario(*yaml, o.scenario_path);
  if (!spec.ok()) return spec.status();
  config["scene"] = dashboard::SceneJson(*spec);
  record.config_json = config.dump();

  rpc::Supervisor supervisor(o.log_dir);
  absl::StatusOr<Services> services = StartServices(o, supervisor);
  if (!services.ok()) return services.status();

  auto admin = v1::WorldAdmin::NewStub(rpc::MakeChannel(services->world));
  auto broker = v1::Broker::NewStub(rpc::MakeChannel(services->broker));

  v1::ChannelConfig channel;
  channel.set_latency_ticks(o.latency_ticks);
  channel.set_loss_probability(o.loss);
  channel.set_comm_range_m(o.comm_range_m);
  channel.set_seed(o.seed);
  channel.set_expected_agents(o.drones);
  if (auto r = Call<v1::ChannelConfig, v1::ChannelConfig>(
          broker.get(), &v1::Broker::Stub::Configure, channel);
      !r.ok()) {
    return absl::Status(r.status().code(),
                        absl::StrCat("broker: ", r.status().message()));
  }

  v1::LoadScenarioRequest load;
  load.set_yaml(*yaml);
  load.set_source_name(o.scenario_path);
  load.set_drone_count(o.drones);
  load.set_seed(o.seed);
  load.mutable_config()->set_tick_s(o.tick_s);
  load.mutable_config()->set_max_sim_time_s(o.max_sim_time_s);
  load.mutable_config()->set_covered_fraction_done(o.covered_fraction);
  // The drones end a mission themselves (every live drone reports done once
  // its book shows the scenario's p objects covered, Sec. 5.1, and with the
  // explored end once it also knows the area explored); the world only
  // scores.
  load.mutable_config()->set_mission_end(v1::MISSION_END_AGENTS_DONE);
  absl::StatusOr<v1::ScenarioSummary> summary =
      Call<v1::LoadScenarioRequest, v1::ScenarioSummary>(
          admin.get(), &v1::WorldAdmin::Stub::LoadScenario, load);
  if (!summary.ok()) return summary.status();
  record.scenario = summary->name();
  const double tick_s =
      summary->config().tick_s() > 0 ? summary->config().tick_s() : o.tick_s;

  const std::string report_dir = supervisor.log_dir();
  for (int id = 1; id <= o.drones; ++id) {
    rpc::ChildSpec spec;
    spec.name = absl::StrCat("agent-", id);
    spec.binary = "simcov-agent";
    spec.is_server = false;
    spec.args = {"--id",
                 absl::StrCat(id),
                 "--drones",
                 absl::StrCat(o.drones),
                 "--k",
                 absl::StrCat(o.k),
                 "--variant",
                 o.variant,
                 "--seed",
                 absl::StrCat(o.seed),
                 "--objects",
                 absl::StrCat(summary->object_count()),
                 "--end",
                 o.end,
                 "--constellation-seed",
                 absl::StrCat(o.seed),
                 "--area-x",
                 absl::StrCat(summary->size_x_m()),
                 "--area-y",
                 absl::StrCat(summary->size_y_m()),
                 "--world",
                 services->world,
                 "--broker",
                 services->broker,
                 "--perception",
                 services->perception,
                 "--constellation",
                 services->constellation,
                 "--report",
                 absl::StrCat(report_dir, "/agent-", id, ".json"),
                 "--log-level",
                 o.log_level};
    if (auto started = supervisor.Start(spec); !started.ok()) {
      return started.status();
    }
  }

  TrajectoryRecorder trajectories(admin.get(), tick_s);
  v1::StartRequest start;
  start.set_realtime_factor(o.realtime);
  start.set_k(static_cast<uint32_t>(o.k));
  if (auto r = Call<v1::StartRequest, v1::StartResponse>(
          admin.get(), &v1::WorldAdmin::Stub::Start, start);
      !r.ok()) {
    return r.status();
  }
  const auto wall_start = SteadyClock::now();

  v1::Stats stats;
  std::string failure;
  auto last_progress = SteadyClock::now();
  std::set<int> agents_done;
  while (true) {
    std::this_thread::sleep_for(milliseconds(20));
    absl::StatusOr<v1::Stats> now = Call<v1::StatsRequest, v1::Stats>(
        admin.get(), &v1::WorldAdmin::Stub::GetStats, v1::StatsRequest());
    if (!now.ok()) {
      failure = absl::StrCat("world: ", now.status().message());
      break;
    }
    stats = *now;
    if (stats.mission_over()) break;
    for (const rpc::ChildExit& exit : supervisor.PollExited()) {
      int id = 0;
      const bool agent = absl::SimpleAtoi(exit.name.substr(6), &id) &&
                         exit.name.rfind("agent-", 0) == 0;
      const bool clean = exit.exit_code == 0 && exit.signal == 0;
      if (agent && clean) {
        agents_done.insert(id);  // its drone failed; the mission goes on
        continue;
      }
      failure = exit.Describe();
    }
    if (!failure.empty()) break;
    if (o.progress && SteadyClock::now() - last_progress > milliseconds(1000)) {
      last_progress = SteadyClock::now();
      auto coverage = Call<v1::CoverageRequest, v1::Coverage>(
          admin.get(), &v1::WorldAdmin::Stub::GetCoverage,
          v1::CoverageRequest());
      o.progress(stats.sim_time_s(),
                 coverage.ok() ? coverage->overall_fraction() : 0);
    }
  }
  const double wall_s =
      std::chrono::duration<double>(SteadyClock::now() - wall_start).count();
  if (!failure.empty()) {
    (void)Call<v1::StopRequest, v1::Stats>(
        admin.get(), &v1::WorldAdmin::Stub::Stop, v1::StopRequest());
  }

  // Agents leave on the last observation; give them a moment to write.
  const auto agents_give_up = SteadyClock::now() + milliseconds(10000);
  while (SteadyClock::now() < agents_give_up) {
    bool any_agent = false;
    for (const rpc::ChildExit& exit : supervisor.PollExited()) {
      if (exit.name.rfind("agent-", 0) == 0 &&
          (exit.exit_code != 0 || exit.signal != 0) && failure.empty()) {
        failure = exit.Describe();
      }
    }
    for (const std::string& name : supervisor.RunningNames()) {
      if (name.rfind("agent-", 0) == 0) any_agent = true;
    }
    if (!any_agent) break;
    std::this_thread::sleep_for(milliseconds(10));
  }

  auto coverage = Call<v1::CoverageRequest, v1::Coverage>(
      admin.get(), &v1::WorldAdmin::Stub::GetCoverage, v1::CoverageRequest());
  auto truth = Call<v1::GroundTruthRequest, v1::GroundTruth>(
      admin.get(), &v1::WorldAdmin::Stub::GetGroundTruth,
      v1::GroundTruthRequest());
  auto captures = Call<v1::CaptureLogRequest, v1::CaptureLog>(
      admin.get(), &v1::WorldAdmin::Stub::GetCaptureLog,
      v1::CaptureLogRequest());
  auto counters = Call<v1::CountersRequest, v1::Counters>(
      broker.get(), &v1::Broker::Stub::GetCounters, v1::CountersRequest());
  if (auto final_stats = Call<v1::StatsRequest, v1::Stats>(
          admin.get(), &v1::WorldAdmin::Stub::GetStats, v1::StatsRequest());
      final_stats.ok()) {
    stats = *final_stats;
  }
  for (const auto* s : {&coverage.status(), &truth.status(), &captures.status(),
                        &counters.status()}) {
    if (!s->ok()) return *s;
  }
  record.trajectories = trajectories.Take();
  supervisor.StopAll();
  if (o.cpu_usage) *o.cpu_usage = supervisor.usage();
  record.ended_at = Now();

  // Results from world truth.
  record.mission_time_s = stats.sim_time_s();
  record.coverage_fraction = coverage->overall_fraction();
  bool all_covered = coverage->objects_size() > 0;
  for (const v1::ObjectCoverage& c : coverage->objects()) {
    all_covered = all_covered && c.complete();
  }
  // The drones ended it (every live drone said done), or the time limit
  // did; the truth alone says whether it is completed.
  // A mission the drones did not end (the time limit did) is not completed
  // even when the truth shows everything covered: its time is the limit's.
  const bool drones_done = stats.agents_done_at_s() >= 0;
  record.completed = failure.empty() && all_covered && drones_done;
  record.status = !failure.empty()   ? storage::MissionStatus::kFailed
                  : record.completed ? storage::MissionStatus::kCompleted
                  : drones_done ? storage::MissionStatus::kIncompleteCoverage
                                : storage::MissionStatus::kTimeLimit;
  if (drones_done && failure.empty()) {
    // The mission's end is when the last live drone said done.
    record.agents_done_at_s = stats.agents_done_at_s();
    record.mission_time_s = *record.agents_done_at_s;
  }
  if (!failure.empty()) spdlog::error("mission failed: {}", failure);
  record.collisions = stats.collisions() + stats.drone_collisions();
  record.collision_s = stats.collision_time_s();
  record.separation_violations = stats.separation_violations();
  record.object_distance_violations = stats.object_distance_violations();
  record.wall_time_s = wall_s;
  record.sim_speed_factor = wall_s > 0 ? record.mission_time_s / wall_s : 0;

  // δ achieved on the true surfaces (the world's scoring), and the plan's.
  if (coverage->covered_area_m2() > 0) {
    record.mean_delta_px_per_m = coverage->mean_delta_px_per_m();
  }
  double planned_sum = 0;
  int planned_n = 0;
  for (const v1::CaptureResult& c : captures->groups()) {
    storage::Capture capture;
    absl::SimpleAtoi(c.group_id(), &capture.group_id);
    for (uint32_t d : c.drone_ids())
      capture.drone_ids.push_back(static_cast<int>(d));
    capture.tick = static_cast<int64_t>(c.tick());
    capture.valid = c.outcome() == v1::CAPTURE_OUTCOME_VALID;
    capture.reason = c.reason();
    for (int i = 0; i < std::min(4, c.partition_size()); ++i) {
      capture.partition_corners_m[i] = {c.partition(i).x(), c.partition(i).y(),
                                        c.partition(i).z()};
    }
    capture.object_id = c.object_id();
    if (capture.valid && c.planned_delta_px_per_m() > 0) {
      planned_sum += c.planned_delta_px_per_m();
      ++planned_n;
    }
    record.captures.push_back(std::move(capture));
  }
  if (planned_n > 0) record.planned_delta_px_per_m = planned_sum / planned_n;

  // Agents' own accounts: roles, and detection / readiness of objects,
  // associated with the true objects by position.
  std::vector<AgentReport> reports;
  for (int id = 1; id <= o.drones; ++id) {
    absl::StatusOr<AgentReport> report =
        ReadReport(absl::StrCat(report_dir, "/agent-", id, ".json"), id);
    if (!report.ok()) {
      spdlog::warn("{}", std::string(report.status().message()));
      continue;
    }
    reports.push_back(*std::move(report));
  }
  std::map<int, const v1::DroneStats*> drone_stats;
  for (const v1::DroneStats& d : stats.drones()) {
    drone_stats[static_cast<int>(d.drone_id())] = &d;
  }
  for (int id = 1; id <= o.drones; ++id) {
    storage::DroneStats d;
    d.id = id;
    if (drone_stats.count(id))
      d.distance_m = drone_stats[id]->distance_flown_m();
    for (const AgentReport& r : reports) {
      if (r.drone != id) continue;
      for (const storage::RoleInterval& i : r.intervals) {
        const double s = i.end_s - i.start_s;
        switch (i.role) {
          case storage::Role::kExplore:
            d.explore_s += s;
            break;
          case storage::Role::kObserve:
            d.observe_s += s;
            break;
          case storage::Role::kAuction:
            d.auction_s += s;
            break;
          case storage::Role::kCover:
            d.cover_s += s;
            break;
        }
        record.role_intervals.push_back(i);
      }
    }
    record.drone_stats.push_back(d);
  }
  std::map<std::string, const v1::ObjectCoverage*> object_coverage;
  for (const v1::ObjectCoverage& c : coverage->objects()) {
    object_coverage[c.object_id()] = &c;
  }
  for (const v1::GroundTruthShape& object : truth->objects()) {
    storage::ObjectTimes times;
    times.id = object.id();
    geo::Polygon footprint;
    for (const v1::Vec2& v : object.footprint()) {
      footprint.push_back(geo::Vec2(v.x(), v.y()));
    }
    for (const AgentReport& r : reports) {
      for (const AgentReport::Object& seen : r.objects) {
        const bool here =
            geo::PointInPolygon(footprint, seen.center_m) ||
            geo::DistanceToBoundary(footprint, seen.center_m) < 10;
        if (!here) continue;
        auto earliest = [](std::optional<double>& slot, double value) {
          if (value >= 0 && (!slot || value < *slot)) slot = value;
        };
        earliest(times.detected_at_s, seen.detected_at_s);
        earliest(times.ready_at_s, seen.ready_at_s);
      }
    }
    if (auto it = object_coverage.find(object.id());
        it != object_coverage.end() && it->second->completed_at_s() >= 0) {
      times.covered_at_s = it->second->completed_at_s();
    }
    record.objects.push_back(times);
  }

  record.messages.sent = static_cast<int64_t>(counters->sent());
  record.messages.delivered = static_cast<int64_t>(counters->delivered());
  record.messages.dropped = static_cast<int64_t>(counters->dropped());
  for (const v1::TypeCounters& t : counters->by_type()) {
    record.messages_by_type[t.type()] = storage::MessageCounts{
        static_cast<int64_t>(t.sent()), static_cast<int64_t>(t.delivered()),
        static_cast<int64_t>(t.dropped())};
  }
  return record;
}

namespace {

// User and system CPU seconds by group, groups in a fixed order.
std::vector<std::pair<std::string, rpc::ChildUsage>> CpuGroups(
    const std::vector<rpc::ChildUsage>& usage) {
  std::vector<std::pair<std::string, rpc::ChildUsage>> groups;
  for (const char* name :
       {"world", "perception", "constellation", "broker", "agents"}) {
    groups.push_back({name, rpc::ChildUsage{name}});
  }
  for (const rpc::ChildUsage& u : usage) {
    const std::string group =
        u.name.rfind("agent-", 0) == 0 ? "agents" : u.name;
    for (auto& [name, sum] : groups) {
      if (name != group) continue;
      sum.user_s += u.user_s;
      sum.system_s += u.system_s;
    }
  }
  return groups;
}

}  // namespace

nlohmann::json CpuJson(const std::vector<rpc::ChildUsage>& usage,
                       double mission_time_s) {
  nlohmann::json out = nlohmann::json::object();
  double total = 0;
  for (const auto& [name, sum] : CpuGroups(usage)) {
    out[name] = {{"user_s", sum.user_s}, {"system_s", sum.system_s}};
    total += sum.user_s + sum.system_s;
  }
  out["total"] = total;
  out["ms_per_sim_s"] = mission_time_s > 0 ? 1000 * total / mission_time_s : 0;
  return out;
}

std::string FormatCpu(const std::vector<rpc::ChildUsage>& usage,
                      double mission_time_s) {
  std::string out = "CPU";
  double total = 0, system = 0;
  for (const auto& [name, sum] : CpuGroups(usage)) {
    absl::StrAppendFormat(&out, "  %s %.1f s", name, sum.user_s + sum.system_s);
    total += sum.user_s + sum.system_s;
    system += sum.system_s;
  }
  absl::StrAppendFormat(
      &out, "  (%.0f ms per simulated second, %.0f %% in the kernel)\n",
      mission_time_s > 0 ? 1000 * total / mission_time_s : 0,
      total > 0 ? 100 * system / total : 0);
  return out;
}

std::string FormatSummary(const storage::MissionRecord& r) {
  std::string out;
  absl::StrAppendFormat(
      &out, "mission %s  scenario %s  variant %s  k=%d  m=%d  seed %d\n", r.uid,
      r.scenario, storage::VariantName(r.variant), r.k, r.drones, r.seed);
  auto opt = [](const std::optional<double>& v) {
    return v ? absl::StrFormat("%.1f", *v) : std::string("-");
  };
  absl::StrAppendFormat(
      &out,
      "status %s  mission time %.1f s  drones done at %s s  coverage %.1f %%\n",
      storage::MissionStatusName(r.status), r.mission_time_s,
      opt(r.agents_done_at_s), 100 * r.coverage_fraction);
  absl::StrAppendFormat(&out,
                        "delta achieved on the true surfaces %s px/m, "
                        "planned %s px/m\n",
                        opt(r.mean_delta_px_per_m),
                        opt(r.planned_delta_px_per_m));
  absl::StrAppendFormat(
      &out,
      "collisions %d (%.1f s in contact)  separation violations %d  "
      "object-distance violations %d\n",
      r.collisions, r.collision_s, r.separation_violations,
      r.object_distance_violations);
  absl::StrAppendFormat(&out, "messages %d sent / %d delivered / %d dropped\n",
                        r.messages.sent, r.messages.delivered,
                        r.messages.dropped);
  absl::StrAppendFormat(&out, "wall time %.2f s  speed %.0fx real time\n\n",
                        r.wall_time_s, r.sim_speed_factor);
  absl::StrAppendFormat(&out, "%-16s %10s %10s %10s\n", "object", "detected",
                        "ready", "covered");
  for (const storage::ObjectTimes& o : r.objects) {
    absl::StrAppendFormat(&out, "%-16s %10s %10s %10s\n", o.id,
                          opt(o.detected_at_s), opt(o.ready_at_s),
                          opt(o.covered_at_s));
  }
  absl::StrAppendFormat(&out, "\n%-6s %9s %9s %9s %9s %10s\n", "drone",
                        "explore", "observe", "auction", "cover", "distance");
  for (const storage::DroneStats& d : r.drone_stats) {
    absl::StrAppendFormat(&out, "%-6d %8.1fs %8.1fs %8.1fs %8.1fs %9.0fm\n",
                          d.id, d.explore_s, d.observe_s, d.auction_s,
                          d.cover_s, d.distance_m);
  }
  return out;
}

}  // namespace simcov::cli
