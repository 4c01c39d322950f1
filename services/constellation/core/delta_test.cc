#include "services/constellation/core/delta.h"

#include <gtest/gtest.h>

#include <cmath>

namespace simcov::constellation {
namespace {

// delta* = ((1 - lambda) delta_max P / (2 lambda C))^(1/3),
// C = 2 k lambda_as sum(L H) / (w h), clamped to the limits.
double ClosedForm(const Options& o, double sum_lh) {
  const double c = 2.0 * o.k * o.lambda_as * sum_lh /
                   (o.camera.width_px * o.camera.height_px);
  const double delta_max = o.camera.DeltaMaxPxPerM(o.safe_distance_m);
  const double d = std::cbrt((1 - o.lambda) * delta_max * o.parallel_teams /
                             (2 * o.lambda * c));
  return std::clamp(d, o.delta_min_px_per_m, DeltaUpperLimit(o));
}

TEST(DeltaTest, MatchesClosedFormOverParameters) {
  for (int k : {1, 2, 3}) {
    for (double lambda : {0.1, 0.5, 0.7, 0.95}) {
      for (double sum_lh : {50.0, 1152.0, 20000.0}) {
        for (int teams : {1, 3}) {
          Options o;
          o.k = k;
          o.lambda = lambda;
          o.parallel_teams = teams;
          const DeltaChoice c = ChooseDelta(o, sum_lh);
          const double expected = ClosedForm(o, sum_lh);
          EXPECT_NEAR(c.delta_px_per_m, expected, 1e-6 * expected)
              << "k=" << k << " lambda=" << lambda << " sum=" << sum_lh;
          EXPECT_NEAR(c.j_mo, lambda * c.j_nc + (1 - lambda) * c.j_cq, 1e-12);
        }
      }
    }
  }
}

TEST(DeltaTest, PaperBoxValues) {
  Options o;  // lambda 0.7, lambda_as 1.5, paper camera
  o.k = 2;
  const double sum_lh = 64.0 * 18.0;  // 20 x 12 x 18 m box
  const DeltaChoice c = ChooseDelta(o, sum_lh);
  EXPECT_NEAR(c.delta_max_px_per_m, 554.3, 0.1);
  EXPECT_NEAR(c.delta_px_per_m, 32.9, 0.1);
  EXPECT_NEAR(c.j_cq, 554.3 / 32.9, 0.05);
}

TEST(DeltaTest, LimitsAtLambdaEnds) {
  Options o;
  o.k = 2;
  o.lambda = 0;  // only quality counts: the upper limit
  EXPECT_NEAR(ChooseDelta(o, 1000).delta_px_per_m, DeltaUpperLimit(o), 1e-9);
  o.lambda = 1;  // only the number of points: the lower limit
  EXPECT_NEAR(ChooseDelta(o, 1000).delta_px_per_m, o.delta_min_px_per_m, 1e-9);
}

TEST(DeltaTest, UpperLimitKeepsBaselinesInsidePartition) {
  Options o;
  o.k = 3;
  // (k - 1) * 3 m <= L_P = w / (2 delta).
  EXPECT_NEAR(DeltaUpperLimit(o), 1920.0 / (2 * 2 * 3.0), 1e-9);
  o.k = 1;
  EXPECT_NEAR(DeltaUpperLimit(o), o.camera.DeltaMaxPxPerM(3.0), 1e-9);
}

TEST(DeltaTest, ParallelTeamsRaiseDelta) {
  Options o;
  o.k = 2;
  const double one = ChooseDelta(o, 5000).delta_px_per_m;
  o.parallel_teams = 4;
  const double four = ChooseDelta(o, 5000).delta_px_per_m;
  EXPECT_NEAR(four / one, std::cbrt(4.0), 1e-6);
}

TEST(DeltaTest, FixedModeKeepsDelta) {
  Options o;
  o.delta_mode = DeltaMode::kFixed;
  o.fixed_delta_px_per_m = 123;
  EXPECT_EQ(ChooseDelta(o, 1000).delta_px_per_m, 123);
}

}  // namespace
}  // namespace simcov::constellation
