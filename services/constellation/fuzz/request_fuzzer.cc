// libFuzzer target: random requests through the validator and the planner.
// Bytes are decoded into a Request (numbers may be NaN, infinite, huge or
// negative); the planner must either reject the request with
// INVALID_ARGUMENT or return a plan whose every number is finite and whose
// feasible partitions have k viewpoints. Budgets are kept small so that
// each input runs in milliseconds.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "services/constellation/core/planner.h"

namespace sc = simcov::constellation;
namespace geo = simcov::geo;

namespace {

class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  uint8_t Byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  uint64_t U64() {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v = (v << 8) | Byte();
    return v;
  }
  // Mostly plausible values, sometimes raw bit patterns (NaN, inf, ...).
  double Number(double scale) {
    const uint8_t mode = Byte();
    if (mode % 8 == 0) {
      const uint64_t bits = U64();
      double v;
      std::memcpy(&v, &bits, sizeof v);
      return v;
    }
    const int16_t raw = static_cast<int16_t>((Byte() << 8) | Byte());
    return raw / 32768.0 * scale;
  }
  // A value with a default: most inputs keep the default.
  double Maybe(double def, double scale) {
    return Byte() % 4 == 0 ? Number(scale) : def;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

geo::Polygon Footprint(Reader& in) {
  if (in.Byte() % 2 == 0) {
    const geo::Vec2 center(in.Number(200), in.Number(200));
    const geo::Vec2 size(in.Number(60), in.Number(60));
    return geo::BoxFootprint(center, size, in.Number(4));
  }
  geo::Polygon p(3 + in.Byte() % 6);
  for (geo::Vec2& v : p) v = geo::Vec2(in.Number(80), in.Number(80));
  return p;
}

void Check(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Reader in(data, size);
  sc::Request r;
  sc::Options& o = r.options;
  o.k = in.Byte() % 10;  // 0 and 9 are invalid
  o.lambda = in.Maybe(o.lambda, 1.5);
  o.lambda_as = in.Maybe(o.lambda_as, 4);
  o.lambda_de = in.Maybe(o.lambda_de, 10);
  o.lambda_me = in.Maybe(o.lambda_me, 10);
  o.epsilon_d_px = in.Maybe(o.epsilon_d_px, 5);
  o.match_a = in.Maybe(o.match_a, 2);
  o.match_b_per_rad = in.Maybe(o.match_b_per_rad, 10);
  o.safe_distance_m = in.Maybe(o.safe_distance_m, 10);
  o.drone_separation_m = in.Maybe(o.drone_separation_m, 10);
  o.delta_min_px_per_m = in.Maybe(o.delta_min_px_per_m, 100);
  if (in.Byte() % 3 == 0) {
    o.delta_mode = sc::DeltaMode::kFixed;
    o.fixed_delta_px_per_m = in.Number(600);
  }
  o.relaxation = static_cast<sc::RelaxationMode>(in.Byte() % 3);
  o.relax_distance_fraction = in.Maybe(o.relax_distance_fraction, 0.6);
  if (in.Byte() % 8 == 0) {
    o.camera.focal_px = in.Number(3000);
    o.camera.width_px = in.Number(4000);
    o.camera.height_px = in.Number(3000);
    o.camera.hfov_rad = in.Number(3.5);
  }
  // Small budgets keep inputs fast; some are out of range on purpose (and
  // only out of range: a valid large budget is a slow input, not a bug, and
  // ran into the fuzzer's per-input timeout).
  auto out_of_range = [&](int below, int above, int step) {
    const int pick = in.Byte();
    return pick % 2 == 0 ? below - pick / 2 : above + step * (1 + pick / 2);
  };
  o.population =
      in.Byte() % 16 == 0
          ? (in.Byte() % 2 == 0 ? out_of_range(7, sc::kMaxPopulation, 4)
                                : 8 + 4 * (in.Byte() % 3) + 1)
          : 8 + 4 * (in.Byte() % 3);
  o.generations = in.Byte() % 16 == 0 ? out_of_range(0, sc::kMaxGenerations, 1)
                                      : 1 + in.Byte() % 3;
  o.seed = in.U64();
  o.parallel_teams = in.Byte() % 5;
  for (int i = in.Byte() % 3; i > 0; --i)
    o.wall_indices.push_back(in.Byte() % 8);

  r.object.footprint = Footprint(in);
  r.object.height_m = in.Number(60);
  for (int i = in.Byte() % 4 == 0 ? 1 + in.Byte() % 3 : 0; i > 0; --i) {
    geo::Wall w;
    w.start = geo::Vec2(in.Number(80), in.Number(80));
    w.end = geo::Vec2(in.Number(80), in.Number(80));
    w.base_z_m = in.Maybe(0, 10);
    w.height_m = in.Number(40);
    r.object.walls.push_back(w);
  }
  if (in.Byte() % 3 == 0) {
    r.surroundings.has_bounds = true;
    r.surroundings.bounds_min = geo::Vec2(in.Number(300), in.Number(300));
    r.surroundings.bounds_max = geo::Vec2(in.Number(300), in.Number(300));
  }
  for (int i = in.Byte() % 3; i > 0; --i) {
    r.surroundings.others.push_back({Footprint(in), in.Number(60)});
  }

  const absl::Status valid = sc::ValidateRequest(r);
  const absl::StatusOr<sc::Plan> plan = sc::ComputePlan(r);
  if (!valid.ok()) {
    Check(plan.status().code() == absl::StatusCode::kInvalidArgument);
    return 0;
  }
  if (!plan.ok()) {  // only the partition cap may still reject it
    Check(plan.status().code() == absl::StatusCode::kInvalidArgument);
    return 0;
  }
  Check(std::isfinite(plan->delta.delta_px_per_m) &&
        plan->delta.delta_px_per_m > 0 && std::isfinite(plan->delta.j_mo));
  Check(plan->feasible + plan->infeasible ==
        static_cast<int>(plan->partitions.size()));
  for (const sc::PartitionPlan& p : plan->partitions) {
    if (p.status == sc::PartitionStatus::kFeasible) {
      Check(p.viewpoints.size() == static_cast<size_t>(o.k));
      Check(std::isfinite(p.evaluation.j_co));
      for (const sc::Viewpoint& v : p.viewpoints) {
        Check(v.pose.position.allFinite());
        Check(std::isfinite(v.pose.YawRad()) &&
              std::isfinite(v.pose.PitchRad()));
      }
    } else {
      Check(!p.reason.empty() && p.viewpoints.empty());
    }
  }
  return 0;
}
