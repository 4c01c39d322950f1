#include "agents/core/known_models.h"

#include <gtest/gtest.h>

#include <cmath>

namespace simcov::agent {
namespace {

TEST(KnownModelsTest, HeightUnderFollowsAConcaveFootprint) {
  KnownModels models;
  // An L: its inner corner is inside the hull but beside the building.
  models.SetFootprint(
      1, {{0, 0}, {30, 0}, {30, 15}, {15, 15}, {15, 35}, {0, 35}}, 24);
  EXPECT_DOUBLE_EQ(*models.HeightUnder({5, 5}, 1.5), 24);
  EXPECT_DOUBLE_EQ(*models.HeightUnder({16, 16}, 1.5), 24);  // 1 m off
  EXPECT_FALSE(models.HeightUnder({22, 22}, 1.5).has_value());
}

TEST(KnownModelsTest, HeightUnderIsTheTallestFootprintNearby) {
  KnownModels models;
  EXPECT_FALSE(models.HeightUnder({0, 0}, 1.5).has_value());
  models.SetFootprint(1, geo::BoxFootprint({0, 0}, {10, 10}, 0), 10);
  models.SetFootprint(2, geo::BoxFootprint({8, 0}, {4, 4}, 0), 25);
  models.SetFootprint(3, geo::BoxFootprint({-30, 0}, {4, 4}, 0));  // unknown
  models.SetFootprint(4, {{0, 0}, {1, 1}}, 5);  // not a polygon: ignored
  EXPECT_DOUBLE_EQ(*models.HeightUnder({-2, 0}, 1.5), 10);
  EXPECT_DOUBLE_EQ(*models.HeightUnder({-5.5, 3}, 1.5), 10);  // 0.5 m out
  EXPECT_DOUBLE_EQ(*models.HeightUnder({7, 0}, 1.5), 25);     // both: tallest
  EXPECT_FALSE(models.HeightUnder({0, 8}, 1.5).has_value());
  EXPECT_TRUE(std::isinf(*models.HeightUnder({-30, 0}, 1.5)));
  // Replacing a footprint replaces its height; removing forgets it.
  models.SetFootprint(1, geo::BoxFootprint({0, 0}, {10, 10}, 0), 12);
  EXPECT_DOUBLE_EQ(*models.HeightUnder({-2, 0}, 1.5), 12);
  models.Remove(1);
  EXPECT_FALSE(models.HeightUnder({-2, 0}, 1.5).has_value());
}

}  // namespace
}  // namespace simcov::agent
