// Stored sample missions for the dashboard's browser test and benchmark:
// storage's sample records, given the scene (area and footprints) of real
// scenario files so that the map has buildings to draw.
#ifndef SIMCOV_SERVICES_DASHBOARD_TESTING_SAMPLE_DATA_H_
#define SIMCOV_SERVICES_DASHBOARD_TESTING_SAMPLE_DATA_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "storage/mission.h"
#include "storage/store.h"

namespace simcov::dashboard::testing {

struct SampleDataOptions {
  int missions = 12;  // how many to store, seeds 1..missions
  // Scenario files whose scenes the missions get, in turn ("A" missions the
  // first, "B" missions the second, as storage's samples alternate).
  std::vector<std::string> scenario_files;
  bool timelines = true;    // role intervals, captures, trajectories
  int drones = 4;           // m
  double duration_s = 300;  // simulated mission length, seconds
  // Missions with seed <= study_missions belong to study `study`, with k
  // cycling 1..3 so the study view has cells to compare.
  std::string study = "paper";
  int study_missions = 8;
};

// The record for `seed`: MakeSampleMission plus the scene in its config
// and the scene's object ids on its objects and captures.
absl::StatusOr<storage::MissionRecord> SampleMissionWithScene(
    uint64_t seed, const SampleDataOptions& options);

// Stores options.missions records; returns their ids in seed order.
absl::StatusOr<std::vector<int64_t>> StoreSampleMissions(
    storage::Store& store, const SampleDataOptions& options);

}  // namespace simcov::dashboard::testing

#endif  // SIMCOV_SERVICES_DASHBOARD_TESTING_SAMPLE_DATA_H_
