#include "services/perception/core/config.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace simcov::perception {

absl::Status Config::Validate() const {
  if (absl::Status s = detection.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("detection.", s.message()));
  }
  if (absl::Status s = abstraction.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("abstraction.", s.message()));
  }
  if (absl::Status s = capture_check.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("capture_check.", s.message()));
  }
  if (!std::isfinite(frame_max_range_m) || frame_max_range_m <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("frame_max_range_m must be > 0, got ", frame_max_range_m));
  }
  if (max_points_per_detection < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_points_per_detection must be >= 0, got ",
                     max_points_per_detection));
  }
  if (max_frames_per_abstract < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "max_frames_per_abstract must be >= 1, got ", max_frames_per_abstract));
  }
  if (world_timeout_ms < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("world_timeout_ms must be >= 1, got ", world_timeout_ms));
  }
  return absl::OkStatus();
}

}  // namespace simcov::perception
