#include "world/decompose.h"

#include <gtest/gtest.h>

namespace simcov::world {
namespace {

double TotalArea(const std::vector<geo::Polygon>& pieces) {
  double a = 0;
  for (const geo::Polygon& p : pieces) a += geo::SignedArea(p);
  return a;
}

TEST(DecomposeTest, ConvexPolygonIsOnePiece) {
  const geo::Polygon box = geo::BoxFootprint({3, 4}, {10, 6}, 0.3);
  std::vector<std::vector<int>> edges;
  const auto pieces = ConvexDecompose(box, &edges);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(edges[0], (std::vector<int>{0, 1, 2, 3}));
}

TEST(DecomposeTest, LShapeGivesTwoConvexPiecesCoveringIt) {
  const geo::Polygon l = {{0, 0},   {30, 0},  {30, 15},
                          {15, 15}, {15, 35}, {0, 35}};
  std::vector<std::vector<int>> edges;
  const auto pieces = ConvexDecompose(l, &edges);
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_NEAR(TotalArea(pieces), geo::SignedArea(l), 1e-9);
  int outer = 0, inner = 0;
  for (size_t k = 0; k < pieces.size(); ++k) {
    EXPECT_TRUE(IsConvex(pieces[k]));
    EXPECT_GT(geo::SignedArea(pieces[k]), 0);
    for (int e : edges[k]) (e >= 0 ? outer : inner)++;
  }
  // One diagonal, seen from both pieces; every input edge or part of one.
  EXPECT_EQ(inner, 2);
  EXPECT_GE(outer, 6);
  // Points inside the L are inside exactly one piece (away from the cut).
  for (const geo::Vec2& p :
       {geo::Vec2(2, 7), geo::Vec2(28, 3), geo::Vec2(4, 33)}) {
    int in = 0;
    for (const auto& piece : pieces) in += geo::PointInPolygon(piece, p);
    EXPECT_EQ(in, 1) << p.transpose();
  }
  EXPECT_FALSE(IsConvex(l));
}

TEST(DecomposeTest, CombShapeStaysExactAndConvex) {
  // A comb with three teeth: five reflex-free pieces at most 4x optimal.
  const geo::Polygon comb = {{0, 0},   {50, 0},  {50, 30}, {40, 30},
                             {40, 10}, {30, 10}, {30, 30}, {20, 30},
                             {20, 10}, {10, 10}, {10, 30}, {0, 30}};
  const auto pieces = ConvexDecompose(comb);
  EXPECT_NEAR(TotalArea(pieces), geo::SignedArea(comb), 1e-9);
  EXPECT_LE(pieces.size(), 8u);
  EXPECT_GE(pieces.size(), 4u);
  for (const auto& p : pieces) EXPECT_TRUE(IsConvex(p));
}

TEST(DecomposeTest, ScenarioHallPentagonIsConvex) {
  const geo::Polygon hall = {
      {-80, 50}, {-50, 50}, {-50, 70}, {-65, 80}, {-80, 70}};
  EXPECT_EQ(ConvexDecompose(hall).size(), 1u);
}

}  // namespace
}  // namespace simcov::world
