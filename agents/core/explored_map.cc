#include "agents/core/explored_map.h"

#include <algorithm>
#include <cmath>

namespace simcov::agent {
namespace {

double Wrap(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace

ExploredMap::ExploredMap(const geo::Vec2& area_min_m,
                         const geo::Vec2& area_max_m, double cell_m)
    : min_m_(area_min_m), cell_m_(cell_m) {
  cols_ = std::max(
      1,
      static_cast<int>(std::ceil((area_max_m.x() - area_min_m.x()) / cell_m)));
  rows_ = std::max(
      1,
      static_cast<int>(std::ceil((area_max_m.y() - area_min_m.y()) / cell_m)));
  bits_.assign((static_cast<size_t>(cols_) * rows_ + 7) / 8, '\0');
}

bool ExploredMap::Seen(int col, int row) const {
  const size_t i = static_cast<size_t>(row) * cols_ + col;
  return (static_cast<uint8_t>(bits_[i / 8]) >> (i % 8)) & 1;
}

void ExploredMap::MarkView(const CameraView& view) {
  const double height = view.position_m.z();
  if (!(height > 0)) return;
  // Ground distances the view can reach at all: bounds the cells to test.
  const double reach =
      std::sqrt(std::max(0.0, view.range_m * view.range_m - height * height));
  const int c0 = std::max(
      0,
      static_cast<int>((view.position_m.x() - reach - min_m_.x()) / cell_m_));
  const int c1 = std::min(
      cols_ - 1,
      static_cast<int>((view.position_m.x() + reach - min_m_.x()) / cell_m_));
  const int r0 = std::max(
      0,
      static_cast<int>((view.position_m.y() - reach - min_m_.y()) / cell_m_));
  const int r1 = std::min(
      rows_ - 1,
      static_cast<int>((view.position_m.y() + reach - min_m_.y()) / cell_m_));
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      if (Seen(c, r)) continue;
      const geo::Vec2 centre =
          min_m_ + geo::Vec2((c + 0.5) * cell_m_, (r + 0.5) * cell_m_);
      const geo::Vec2 d = centre - view.position_m.head<2>();
      const double ground = d.norm();
      if (std::hypot(ground, height) > view.range_m) continue;
      if (std::abs(Wrap(std::atan2(d.y(), d.x()) - view.yaw_rad)) >
          view.hfov_rad / 2) {
        continue;
      }
      const double elevation = -std::atan2(height, ground);
      if (std::abs(elevation - view.pitch_rad) > view.vfov_rad / 2) continue;
      const size_t i = static_cast<size_t>(r) * cols_ + c;
      bits_[i / 8] = static_cast<char>(static_cast<uint8_t>(bits_[i / 8]) |
                                       (1u << (i % 8)));
      ++seen_;
    }
  }
}

bool ExploredMap::Merge(const std::string& bits) {
  if (bits.size() != bits_.size()) return false;
  for (size_t b = 0; b < bits_.size(); ++b) {
    bits_[b] = static_cast<char>(static_cast<uint8_t>(bits_[b]) |
                                 static_cast<uint8_t>(bits[b]));
  }
  seen_ = 0;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) seen_ += Seen(c, r);
  }
  return true;
}

double ExploredMap::Fraction() const {
  return static_cast<double>(seen_) / (static_cast<double>(cols_) * rows_);
}

}  // namespace simcov::agent
