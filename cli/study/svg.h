// Hand-written SVG for the study figures: a small document writer and the
// two chart kinds the paper uses (grouped bars with error bars, horizontal
// timelines). Every data bar carries class="bar" and a data-cell attribute
// naming what it shows, so the figures can be checked by tools; so do the
// markers of cells whose missions did not all complete (class="incomplete")
// or had a collision (class="collision"), each explained by a legend line.
#ifndef SIMCOV_CLI_STUDY_SVG_H_
#define SIMCOV_CLI_STUDY_SVG_H_

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"

namespace simcov::study {

// Escapes &, <, >, " and ' for XML text and attribute values.
std::string XmlEscape(absl::string_view text);

// An SVG document built element by element; coordinates in pixels, y down.
class Svg {
 public:
  Svg(double width_px, double height_px);

  // `attrs` is appended verbatim inside the tag (already escaped), e.g.
  // R"(class="bar" data-cell="...")".
  void Rect(double x, double y, double w, double h, absl::string_view fill,
            absl::string_view attrs = "");
  void Line(double x1, double y1, double x2, double y2,
            absl::string_view stroke, double width_px = 1,
            absl::string_view attrs = "");
  // A closed polygon through `points` ({x, y} pixels); `title` (escaped
  // here) becomes its tooltip when not empty.
  void Polygon(const std::vector<std::array<double, 2>>& points,
               absl::string_view fill, absl::string_view attrs = "",
               absl::string_view title = "");
  // anchor: "start", "middle" or "end".
  void Text(double x, double y, absl::string_view text, double size_px = 12,
            absl::string_view anchor = "start", absl::string_view attrs = "");
  std::string Render() const;

 private:
  double width_, height_;
  std::string body_;
};

// Axis ticks: 0, step, 2 step, ... up to at least max_value, with a step of
// 1, 2 or 5 times a power of ten and at most about `target` ticks.
std::vector<double> NiceTicks(double max_value, int target = 6);

struct Bar {
  std::string label;            // legend name (e.g. "AD")
  double value = 0;             // bar height, in the axis unit
  std::optional<double> error;  // ± whisker (standard deviation)
  std::string color;            // fill, "#rrggbb"
  std::string cell;  // data-cell attribute, e.g. "scenario-a AD k=2 m=4"
  std::string note;  // tooltip text (e.g. "n = 10")
  // No value to draw (no completed mission in the cell): the bar's place
  // holds only its markers, at the axis.
  bool missing = false;
  // Non-empty when the cell holds missions that did not complete, saying
  // how many and how they ended: a triangle above the bar, with this as
  // its tooltip.
  std::string not_completed{};
  // Non-empty when missions of the cell had a collision, saying how many:
  // a diamond above the bar, with this as its tooltip.
  std::string collided{};
};

struct BarGroup {
  std::string label;  // x-axis label of the group (e.g. "k = 2")
  std::vector<Bar> bars;
};

struct BarPanel {
  std::string title;  // e.g. "m = 4"; empty for a single panel
  std::vector<BarGroup> groups;
};

struct LegendEntry {
  std::string name;
  std::string color;
};

struct ReferenceLine {
  double value = 0;
  std::string label;  // e.g. "δ_max 554.3"
};

// Panels side by side sharing one y axis (starting at 0). When a bar has a
// marker, the legend gains a line explaining it.
std::string GroupedBarChart(const std::string& title,
                            const std::string& y_label,
                            const std::vector<BarPanel>& panels,
                            const std::vector<LegendEntry>& legend,
                            const std::optional<ReferenceLine>& reference = {});

// One row of a timeline: a light segment from detected to ready, a dark one
// from ready to covered, and tick marks at the capture times.
struct TimelineRow {
  std::string label;  // object id
  std::optional<double> detected_s, ready_s, covered_s;
  std::vector<double> capture_s;  // valid captures of the object
  std::string cell;               // data-cell of the bar
};

// What a timeline's mission stands for: the cell it was picked from.
struct CellMarks {
  std::string cell{};           // data-cell of the markers, e.g. "m=4"
  std::string not_completed{};  // as Bar::not_completed, for the cell
  std::string collided{};       // as Bar::collided, for the cell
};

// Horizontal bars over [x_min_s, x_max_s] (simulated seconds). The cell's
// markers, if any, stand beside the title with a legend line each.
std::string TimelineChart(const std::string& title, const std::string& subtitle,
                          const std::vector<TimelineRow>& rows, double x_min_s,
                          double x_max_s, const CellMarks& marks = {});

}  // namespace simcov::study

#endif  // SIMCOV_CLI_STUDY_SVG_H_
