// The record of one mission as simcov stores it: everything `simcov run
// --json` prints, plus the configuration, provenance and the timelines (role
// intervals, captures, sampled trajectories). Plain C++: no JSON, no libpq.
#ifndef SIMCOV_STORAGE_MISSION_H_
#define SIMCOV_STORAGE_MISSION_H_

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace simcov::storage {

// Wall-clock instant with the precision PostgreSQL's timestamptz keeps.
using Timestamp = std::chrono::time_point<std::chrono::system_clock,
                                          std::chrono::microseconds>;

// Assignment variant of Sec. 4.4 / 5.1.
enum class Variant { kAD, kOB, kSB, kFP };

// Drone roles of Fig. 2.
enum class Role { kExplore, kObserve, kAuction, kCover };

// How a mission ended.
enum class MissionStatus {
  kCompleted,  // every object covered (the paper's end condition)
  kTimeLimit,  // the simulated-time limit was reached first
  // The agents ended the mission believing everything covered (every live
  // drone reported done) while the world's truth says otherwise.
  kIncompleteCoverage,
  kFailed,       // a service or agent failed; the mission could not go on
  kInterrupted,  // stopped by the user (SIGINT) before its end
};

// "AD", "OB", "SB", "FP".
absl::string_view VariantName(Variant variant);
absl::StatusOr<Variant> ParseVariant(absl::string_view name);
// "explore", "observe", "auction", "cover".
absl::string_view RoleName(Role role);
absl::StatusOr<Role> ParseRole(absl::string_view name);
// "completed", "time_limit", "incomplete_coverage", "failed",
// "interrupted".
absl::string_view MissionStatusName(MissionStatus status);
absl::StatusOr<MissionStatus> ParseMissionStatus(absl::string_view name);

// Per-object milestones, simulated seconds since the mission start; unset
// while the milestone was not reached.
struct ObjectTimes {
  std::string id;  // object id as the scenario names it ("block-1"); non-empty
  std::optional<double> detected_at_s;  // first detection by any drone
  std::optional<double> ready_at_s;     // constellations computed
  std::optional<double> covered_at_s;   // last partition captured

  bool operator==(const ObjectTimes&) const = default;
};

// Time a drone spent in each role and how far it flew.
struct DroneStats {
  int id = 0;             // 1..m
  double explore_s = 0;   // simulated seconds in the explore role
  double observe_s = 0;   // simulated seconds in the observe role
  double auction_s = 0;   // simulated seconds in the auction role
  double cover_s = 0;     // simulated seconds in the cover role
  double distance_m = 0;  // path length flown, metres

  bool operator==(const DroneStats&) const = default;
};

// Broker counters for one message type or in total.
struct MessageCounts {
  int64_t sent = 0;       // envelopes handed to the broker
  int64_t delivered = 0;  // envelopes delivered to a receiver
  int64_t dropped = 0;    // envelopes lost to the channel model

  bool operator==(const MessageCounts&) const = default;
};

// One interval a drone spent in one role: [start_s, end_s), simulated s.
struct RoleInterval {
  int drone_id = 0;
  Role role = Role::kExplore;
  double start_s = 0;
  double end_s = 0;

  bool operator==(const RoleInterval&) const = default;
};

// One simultaneous capture of a team (k drones at one tick).
struct Capture {
  int64_t group_id = 0;        // capture group as the agents number it
  std::vector<int> drone_ids;  // the k drones of the team
  std::string object_id;       // scenario id of the object captured
  // Corners of the covered partition P, metres, in the order of Sec. 4.3:
  // [x,y,z], [x+L,y,z], [x+L,y,z+H], [x,y,z+H].
  std::array<std::array<double, 3>, 4> partition_corners_m{};
  int64_t tick = 0;    // simulation tick of the capture
  bool valid = false;  // world's geometric check passed
  std::string reason;  // why it was invalid; empty when valid

  bool operator==(const Capture&) const = default;
};

// One trajectory sample of one drone.
struct TrajectorySample {
  int drone_id = 0;
  double t_s = 0;      // simulated seconds
  double x_m = 0;      // metres, east
  double y_m = 0;      // metres, north
  double z_m = 0;      // metres, up
  double yaw_rad = 0;  // radians, counter-clockwise from +x

  bool operator==(const TrajectorySample&) const = default;
};

struct MissionRecord {
  // Identity and provenance.
  int64_t id = 0;                // assigned by the store; 0 before it is stored
  std::string uid;               // UUID made when the mission starts; unique
  std::string scenario;          // scenario name
  std::string scenario_hash;     // content hash of the scenario file
  std::string software_version;  // simcov version that ran the mission
  // Full mission configuration as JSON text. The store keeps the text as
  // given; the JSON form embeds it as an object, so only canonical text
  // (nlohmann::json::dump(): sorted keys, shortest numbers) round-trips
  // through ToJson/FromJson unchanged.
  std::string config_json = "{}";
  std::optional<std::string> study;  // study the mission belongs to
  std::optional<int> run_index;      // run number within its study cell
  Timestamp started_at{};            // wall clock at mission start
  Timestamp ended_at{};              // wall clock at mission end
  MissionStatus status = MissionStatus::kCompleted;

  // Parameters.
  Variant variant = Variant::kAD;
  int k = 1;          // views per constellation
  int drones = 1;     // m
  uint64_t seed = 0;  // mission seed

  // Results (the `simcov run --json` contract).
  bool completed = false;        // every object covered
  double mission_time_s = 0;     // simulated seconds to the end
  double coverage_fraction = 0;  // world truth, 0..1
  // Resolution achieved on the true surfaces, px/m: per covered cell the
  // best capture group's lowest pixel density, averaged over the covered
  // area (the world's truth); unset when nothing was covered. Records
  // stored before planned_delta_px_per_m existed keep the older meaning
  // here, the mean over the captured groups (and planned_delta_px_per_m
  // unset).
  std::optional<double> mean_delta_px_per_m;
  // The plan's resolution, px/m: mean over the mission's captured groups of
  // the δ their constellation was computed for (Eq. 2); unset when nothing
  // was captured.
  std::optional<double> planned_delta_px_per_m;
  // When every live drone had reported done, simulated seconds since the
  // start; unset when the mission ended otherwise (time limit, failure,
  // interruption). Set for kIncompleteCoverage, which is that end.
  std::optional<double> agents_done_at_s;
  std::vector<ObjectTimes> objects;
  std::vector<DroneStats> drone_stats;
  MessageCounts messages;  // totals over every type
  std::map<std::string, MessageCounts> messages_by_type;
  // Safety. Episodes count onsets: a contact or a distance kept too small
  // for many ticks is one.
  int64_t collisions = 0;  // contacts with geometry or another drone
  double collision_s = 0;  // time drones spent in contact, summed, seconds
  int64_t separation_violations = 0;  // drone pairs closer than 3 m
  // A drone closer than 3 m to a building or obstacle.
  int64_t object_distance_violations = 0;
  double wall_time_s = 0;       // wall-clock seconds the mission took
  double sim_speed_factor = 0;  // simulated seconds per wall second

  // Timelines.
  std::vector<RoleInterval> role_intervals;
  std::vector<Capture> captures;
  std::vector<TrajectorySample> trajectories;  // e.g. sampled at 1 Hz

  bool operator==(const MissionRecord&) const = default;
};

// Checks what the store relies on; the message names the field and value,
// e.g. "objects[2].covered_at_s must be finite, got nan". Beyond single
// values: `completed` agrees with `status`, and agents_done_at_s is set
// for kIncompleteCoverage and only for an end by the agents (kCompleted or
// kIncompleteCoverage).
// REQUIRES nothing; does not look at `id`.
absl::Status Validate(const MissionRecord& record);

// A new random (version 4) UUID in its 36-character text form.
std::string NewUuid();

}  // namespace simcov::storage

#endif  // SIMCOV_STORAGE_MISSION_H_
