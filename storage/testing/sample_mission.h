// Deterministic, realistic-looking mission records for tests and benchmarks.
#ifndef SIMCOV_STORAGE_TESTING_SAMPLE_MISSION_H_
#define SIMCOV_STORAGE_TESTING_SAMPLE_MISSION_H_

#include <cstdint>
#include <string>

#include "storage/mission.h"

namespace simcov::storage::testing {

struct SampleShape {
  int drones = 8;             // m
  int k = 2;                  // views per constellation
  int objects = 4;            // buildings (scenario A has 4)
  double duration_s = 600;    // simulated mission length, seconds
  double sample_rate_hz = 1;  // trajectory samples per drone and second
  bool timelines = true;      // role intervals, captures, trajectories
};

// Same seed, same record (the uid too). Doubles are irregular (not round
// decimals) so that exact round-trips are really tested.
MissionRecord MakeSampleMission(uint64_t seed, const SampleShape& shape = {});

// The full JSON of one mission as simcov wrote it (to the spool, or with
// `missions show --json`) before planned_delta_px_per_m, agents_done_at_s,
// collision_s and object_distance_violations existed: none of those keys.
// Uid 3f0b6c1e-8d2a-4c55-9e7b-0a1d2c3e4f50, one object, two drones.
std::string OldFormatMissionJson();

}  // namespace simcov::storage::testing

#endif  // SIMCOV_STORAGE_TESTING_SAMPLE_MISSION_H_
