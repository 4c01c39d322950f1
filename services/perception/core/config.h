// Configuration of the perception service.
#ifndef SIMCOV_SERVICES_PERCEPTION_CORE_CONFIG_H_
#define SIMCOV_SERVICES_PERCEPTION_CORE_CONFIG_H_

#include "absl/status/status.h"
#include "services/perception/core/abstraction.h"
#include "services/perception/core/capture_check.h"
#include "services/perception/core/detection.h"

namespace simcov::perception {

struct Config {
  DetectionConfig detection;      // Perceive
  AbstractionConfig abstraction;  // Abstract
  // CheckCapture; a request's depth_tolerance_m and min_fraction replace
  // the defaults here unless 0.
  CaptureCheckOptions capture_check;
  // Object pixels farther than this from the camera are left out when
  // Abstract back-projects frames fetched by tick, m (a wall-following drone
  // keeps a few metres from the wall; farther objects are other buildings).
  double frame_max_range_m = 30;
  // Largest max_points_per_detection a Perceive call may ask for.
  int max_points_per_detection = 5000;
  // Most frames one Abstract call may fetch from the world.
  int max_frames_per_abstract = 1000;
  // Deadline of each call to the world, ms.
  int world_timeout_ms = 2000;

  // OK when every part is valid; names the bad field.
  absl::Status Validate() const;
};

}  // namespace simcov::perception

#endif  // SIMCOV_SERVICES_PERCEPTION_CORE_CONFIG_H_
