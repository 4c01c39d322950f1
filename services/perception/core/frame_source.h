// Where perception gets depth frames and capture images from: the world service
// in production, a synthetic renderer in tests.
#ifndef SIMCOV_SERVICES_PERCEPTION_CORE_FRAME_SOURCE_H_
#define SIMCOV_SERVICES_PERCEPTION_CORE_FRAME_SOURCE_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "services/perception/core/depth_frame.h"

namespace simcov::perception {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The frame drone `drone_id` rendered at `tick` (0 = its latest).
  // Errors: NOT_FOUND for an unknown drone or a frame no longer kept,
  // UNAVAILABLE when the source cannot be reached. Thread-safe.
  virtual absl::StatusOr<DepthFrame> GetFrame(uint32_t drone_id,
                                              uint64_t tick) = 0;
  // The image drone `drone_id`'s shutter took at `tick` for a capture (not
  // a camera-rate frame). Errors as GetFrame; NOT_FOUND also when the
  // shutter did not fire at `tick`. Thread-safe.
  virtual absl::StatusOr<DepthFrame> GetCapture(uint32_t drone_id,
                                                uint64_t tick) = 0;
};

}  // namespace simcov::perception

#endif  // SIMCOV_SERVICES_PERCEPTION_CORE_FRAME_SOURCE_H_
