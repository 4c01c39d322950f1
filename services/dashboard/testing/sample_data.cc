#include "services/dashboard/testing/sample_data.h"

#include "absl/strings/str_cat.h"
#include "nlohmann/json.hpp"
#include "services/dashboard/core/scene.h"
#include "storage/testing/sample_mission.h"
#include "world/scenario.h"

namespace simcov::dashboard::testing {

absl::StatusOr<storage::MissionRecord> SampleMissionWithScene(
    uint64_t seed, const SampleDataOptions& options) {
  storage::testing::SampleShape shape;
  shape.drones = options.drones;
  shape.duration_s = options.duration_s;
  shape.timelines = options.timelines;
  const bool in_study = static_cast<int>(seed) <= options.study_missions;
  shape.k = in_study ? static_cast<int>(seed % 3) + 1 : 2;
  if (shape.k > shape.drones) shape.k = shape.drones;

  std::optional<world::ScenarioSpec> scene;
  if (!options.scenario_files.empty()) {
    const std::string& file =
        options.scenario_files[(seed % 2) % options.scenario_files.size()];
    absl::StatusOr<world::ScenarioSpec> spec = world::LoadScenarioFile(file);
    if (!spec.ok()) return spec.status();
    scene = *std::move(spec);
    shape.objects = static_cast<int>(scene->objects.size());
  }
  storage::MissionRecord r = storage::testing::MakeSampleMission(seed, shape);
  if (in_study && !options.study.empty()) {
    r.study = options.study;
    r.run_index = static_cast<int>((seed - 1) / 3);
  }
  if (scene) {
    nlohmann::json config = nlohmann::json::parse(r.config_json);
    config["scene"] = SceneJson(*scene);
    r.config_json = config.dump();
    // Storage's samples name objects by index; give them the scene's ids.
    std::map<std::string, std::string> rename;
    for (size_t i = 0; i < r.objects.size() && i < scene->objects.size(); ++i) {
      rename[r.objects[i].id] = scene->objects[i].id;
      r.objects[i].id = scene->objects[i].id;
    }
    for (storage::Capture& c : r.captures) {
      if (auto it = rename.find(c.object_id); it != rename.end()) {
        c.object_id = it->second;
      }
    }
  }
  return r;
}

absl::StatusOr<std::vector<int64_t>> StoreSampleMissions(
    storage::Store& store, const SampleDataOptions& options) {
  std::vector<int64_t> ids;
  for (int seed = 1; seed <= options.missions; ++seed) {
    absl::StatusOr<storage::MissionRecord> r =
        SampleMissionWithScene(static_cast<uint64_t>(seed), options);
    if (!r.ok()) return r.status();
    absl::StatusOr<storage::SaveResult> saved = store.SaveMission(*r);
    if (!saved.ok()) {
      return absl::Status(saved.status().code(),
                          absl::StrCat("storing sample mission ", seed, ": ",
                                       saved.status().message()));
    }
    ids.push_back(saved->id);
  }
  return ids;
}

}  // namespace simcov::dashboard::testing
