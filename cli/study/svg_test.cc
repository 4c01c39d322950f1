#include "cli/study/svg.h"

#include <gtest/gtest.h>

#include "cli/study/testing/xml_check.h"

namespace simcov::study {
namespace {

using testing::CountOf;
using testing::XmlProblem;

TEST(XmlCheck, RejectsBrokenXml) {
  EXPECT_EQ(XmlProblem("<a><b x=\"1\"/></a>"), "");
  EXPECT_NE(XmlProblem("<a><b></a>"), "");
  EXPECT_NE(XmlProblem("<a x=1/>"), "");
  EXPECT_NE(XmlProblem("<a>R&D</a>"), "");
  EXPECT_NE(XmlProblem("<a/><b/>"), "");
  EXPECT_NE(XmlProblem("<a x=\"<\"/>"), "");
}

TEST(Svg, EscapesTextAndAttributes) {
  EXPECT_EQ(XmlEscape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
  Svg svg(100, 50);
  svg.Text(1, 2, "R&D <δ>");
  svg.Rect(0, 0, 10, 10, "#fff", "data-cell=\"" + XmlEscape("a\"&b") + "\"");
  const std::string out = svg.Render();
  EXPECT_EQ(XmlProblem(out), "") << out;
  EXPECT_NE(out.find("R&amp;D &lt;δ&gt;"), std::string::npos);
}

TEST(Svg, NiceTicksCoverTheRange) {
  EXPECT_EQ(NiceTicks(95), (std::vector<double>{0, 20, 40, 60, 80, 100}));
  EXPECT_EQ(NiceTicks(554.3), (std::vector<double>{0, 200, 400, 600}));
  const std::vector<double> unit = NiceTicks(1);
  ASSERT_EQ(unit.size(), 6u);
  EXPECT_DOUBLE_EQ(unit[1], 0.2);
  EXPECT_DOUBLE_EQ(unit.back(), 1);
  EXPECT_EQ(NiceTicks(0), (std::vector<double>{0, 1}));
}

TEST(Svg, GroupedBarChartHasOneBarPerValue) {
  std::vector<BarPanel> panels(2);
  int bars = 0;
  for (int p = 0; p < 2; ++p) {
    panels[p].title = "m = " + std::to_string(2 * p + 2);
    for (int k = 1; k <= 3; ++k) {
      BarGroup g;
      g.label = "k=" + std::to_string(k);
      for (int v = 0; v < (k == 3 && p == 0 ? 2 : 4); ++v) {
        g.bars.push_back({.label = "V",
                          .value = 100.0 * k + v,
                          .error = 7,
                          .color = "#123456",
                          .cell = "A & \"" + std::to_string(bars) + "\"",
                          .note = ""});
        ++bars;
      }
      panels[p].groups.push_back(g);
    }
  }
  const std::string out = GroupedBarChart(
      "t <1>", "y", panels, {{"AD", "#1f5f99"}}, ReferenceLine{554.3, "δ_max"});
  EXPECT_EQ(XmlProblem(out), "") << out;
  EXPECT_EQ(CountOf(out, "class=\"bar\""), bars);
  EXPECT_EQ(CountOf(out, "class=\"error\""), bars);
  EXPECT_EQ(CountOf(out, "class=\"reference\""), 1);
  EXPECT_NE(out.find("data-cell=\"A &amp; &quot;0&quot;\""), std::string::npos);
  EXPECT_NE(out.find("data-value=\"303\""), std::string::npos);
}

TEST(Svg, MarksCellsThatDidNotCompleteOrCollided) {
  auto bar = [](std::string label, double value, std::string cell) {
    return Bar{.label = std::move(label),
               .value = value,
               .error = 5,
               .color = "#123456",
               .cell = std::move(cell),
               .note = "n = 3"};
  };
  BarPanel panel;
  panel.groups.push_back(
      {.label = "k=1",
       .bars = {bar("AD", 100, "plain"), bar("OB", 120, "late"),
                bar("SB", 90, "hit"), bar("FP", 0, "none <done>")}});
  std::vector<Bar>& bars = panel.groups[0].bars;
  bars[1].not_completed = "1 of 3 missions did not complete (1 time limit)";
  bars[2].collided = "2 collisions in 1 of 3 missions";
  bars[3].missing = true;
  bars[3].not_completed =
      "3 of 3 missions did not complete (3 incomplete coverage)";
  bars[3].collided = "1 collision in 1 of 3 missions";
  const std::string out = GroupedBarChart("t", "y", {panel}, {});
  EXPECT_EQ(XmlProblem(out), "") << out;
  EXPECT_EQ(CountOf(out, "class=\"bar\""), 3);  // FP has no value to draw
  EXPECT_EQ(CountOf(out, "class=\"missing\""), 1);
  EXPECT_EQ(CountOf(out, "class=\"incomplete\""), 2);
  EXPECT_EQ(CountOf(out, "class=\"collision\""), 2);
  EXPECT_NE(out.find("class=\"incomplete\" data-cell=\"late\""),
            std::string::npos);
  EXPECT_NE(out.find("class=\"collision\" data-cell=\"none &lt;done&gt;\""),
            std::string::npos);
  EXPECT_NE(out.find("<title>1 of 3 missions did not complete (1 time "
                     "limit)</title>"),
            std::string::npos);
  // One legend line per kind of marker.
  EXPECT_EQ(CountOf(out, "class=\"mark-legend\""), 2);
  EXPECT_NE(out.find("the bar is the mean of the completed ones"),
            std::string::npos);

  // Without markers, no legend line for them.
  panel.groups[0].bars.resize(1);
  const std::string plain = GroupedBarChart("t", "y", {panel}, {});
  EXPECT_EQ(CountOf(plain, "class=\"mark-legend\""), 0);
  EXPECT_EQ(CountOf(plain, "<polygon"), 0);
}

TEST(Svg, TimelineMarksItsCell) {
  std::vector<TimelineRow> rows(1);
  rows[0] = {.label = "block-1",
             .detected_s = 5,
             .ready_s = 10,
             .covered_s = 50,
             .capture_s = {50},
             .cell = "b1"};
  const std::string plain = TimelineChart("Fig", "sub", rows, 0, 60);
  EXPECT_EQ(CountOf(plain, "<polygon"), 0);
  const std::string out = TimelineChart(
      "Fig", "sub", rows, 0, 60,
      {.cell = "scenario-a AD k=2 m=4",
       .not_completed = "1 of 4 missions did not complete (1 time limit)",
       .collided = "1 collision in 1 of 4 missions"});
  EXPECT_EQ(XmlProblem(out), "") << out;
  EXPECT_EQ(CountOf(out,
                    "class=\"incomplete\" data-cell=\"scenario-a AD "
                    "k=2 m=4\""),
            1);
  EXPECT_EQ(CountOf(out, "class=\"collision\""), 1);
  EXPECT_EQ(CountOf(out, "class=\"mark-legend\""), 2);
  EXPECT_NE(out.find("its cell: 1 of 4 missions did not complete (1 time "
                     "limit); the mission shown is one that completed"),
            std::string::npos)
      << out;
}

TEST(Svg, TimelineDrawsReadyToCoveredBars) {
  std::vector<TimelineRow> rows(3);
  rows[0] = {.label = "block-1",
             .detected_s = 10,
             .ready_s = 30,
             .covered_s = 90,
             .capture_s = {40, 60, 90},
             .cell = "block-1"};
  rows[1] = {.label = "block-2",
             .detected_s = 50,
             .ready_s = 70,
             .covered_s = std::nullopt,
             .capture_s = {80},
             .cell = "block-2"};
  rows[2] = {.label = "block-3",
             .detected_s = std::nullopt,
             .ready_s = std::nullopt,
             .covered_s = std::nullopt,
             .capture_s = {},
             .cell = "block-3"};
  const std::string out = TimelineChart("Fig", "sub", rows, 10, 120);
  EXPECT_EQ(XmlProblem(out), "") << out;
  EXPECT_EQ(CountOf(out, "class=\"bar\""), 2);  // block-3 never got ready
  EXPECT_EQ(CountOf(out, "class=\"observe\""), 2);
  EXPECT_EQ(CountOf(out, "class=\"capture\""), 4);
}

}  // namespace
}  // namespace simcov::study
