#include "cli/study/svg.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace simcov::study {
namespace {

std::string Num(double v) { return absl::StrFormat("%.2f", v); }

// Tick label: no trailing zeros ("250", "0.5").
std::string TickLabel(double v) {
  std::string s = absl::StrFormat("%.6g", v);
  return s;
}

constexpr double kMarginLeft = 64, kMarginRight = 16, kMarginTop = 48,
                 kMarginBottom = 64;

constexpr char kIncompleteColor[] = "#c25e00";
constexpr char kCollisionColor[] = "#b00020";
constexpr double kLegendLineH = 16;  // one legend line, pixels

// Rough width of `text` at `size_px` (Helvetica averages about 0.55 em).
double TextWidth(absl::string_view text, double size_px) {
  size_t chars = 0;
  for (char c : text) chars += (c & 0xC0) != 0x80;
  return 0.55 * size_px * static_cast<double>(chars);
}

std::string MarkAttrs(absl::string_view cls, absl::string_view cell) {
  return absl::StrCat("class=\"", cls, "\" data-cell=\"", XmlEscape(cell),
                      "\"");
}

// A cell whose missions did not all complete: a triangle centred at (x, y).
void IncompleteMark(Svg& svg, double x, double y, absl::string_view cell,
                    absl::string_view title) {
  svg.Polygon({{x, y - 5}, {x + 5, y + 4}, {x - 5, y + 4}}, kIncompleteColor,
              cell.empty() ? "" : MarkAttrs("incomplete", cell), title);
}

// A cell with a collision: a diamond centred at (x, y).
void CollisionMark(Svg& svg, double x, double y, absl::string_view cell,
                   absl::string_view title) {
  svg.Polygon({{x, y - 5}, {x + 5, y}, {x, y + 5}, {x - 5, y}}, kCollisionColor,
              cell.empty() ? "" : MarkAttrs("collision", cell), title);
}

constexpr char kIncompleteLegend[] =
    "some missions of the cell did not complete: the bar is the mean of the "
    "completed ones (none completed: marker at the axis)";
constexpr char kCollisionLegend[] = "missions of the cell had a collision";

}  // namespace

std::string XmlEscape(absl::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out.push_back(c);
    }
  }
  return out;
}

Svg::Svg(double width_px, double height_px)
    : width_(width_px), height_(height_px) {}

void Svg::Rect(double x, double y, double w, double h, absl::string_view fill,
               absl::string_view attrs) {
  absl::StrAppend(&body_, "<rect x=\"", Num(x), "\" y=\"", Num(y),
                  "\" width=\"", Num(std::max(0.0, w)), "\" height=\"",
                  Num(std::max(0.0, h)), "\" fill=\"", XmlEscape(fill), "\"",
                  attrs.empty() ? "" : " ", attrs, "/>\n");
}

void Svg::Line(double x1, double y1, double x2, double y2,
               absl::string_view stroke, double width_px,
               absl::string_view attrs) {
  absl::StrAppend(&body_, "<line x1=\"", Num(x1), "\" y1=\"", Num(y1),
                  "\" x2=\"", Num(x2), "\" y2=\"", Num(y2), "\" stroke=\"",
                  XmlEscape(stroke), "\" stroke-width=\"", Num(width_px), "\"",
                  attrs.empty() ? "" : " ", attrs, "/>\n");
}

void Svg::Polygon(const std::vector<std::array<double, 2>>& points,
                  absl::string_view fill, absl::string_view attrs,
                  absl::string_view title) {
  std::string list;
  for (const auto& [x, y] : points) {
    absl::StrAppend(&list, list.empty() ? "" : " ", Num(x), ",", Num(y));
  }
  absl::StrAppend(&body_, "<polygon points=\"", list, "\" fill=\"",
                  XmlEscape(fill), "\"", attrs.empty() ? "" : " ", attrs);
  if (title.empty()) {
    absl::StrAppend(&body_, "/>\n");
  } else {
    absl::StrAppend(&body_, "><title>", XmlEscape(title),
                    "</title></polygon>\n");
  }
}

void Svg::Text(double x, double y, absl::string_view text, double size_px,
               absl::string_view anchor, absl::string_view attrs) {
  absl::StrAppend(&body_, "<text x=\"", Num(x), "\" y=\"", Num(y),
                  "\" font-size=\"", Num(size_px), "\" text-anchor=\"",
                  XmlEscape(anchor), "\"", attrs.empty() ? "" : " ", attrs, ">",
                  XmlEscape(text), "</text>\n");
}

std::string Svg::Render() const {
  return absl::StrCat(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n",
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"", Num(width_),
      "\" height=\"", Num(height_), "\" viewBox=\"0 0 ", Num(width_), " ",
      Num(height_), "\" font-family=\"Helvetica, Arial, sans-serif\">\n",
      "<rect x=\"0\" y=\"0\" width=\"", Num(width_), "\" height=\"",
      Num(height_), "\" fill=\"#ffffff\"/>\n", body_, "</svg>\n");
}

std::vector<double> NiceTicks(double max_value, int target) {
  if (!(max_value > 0) || !std::isfinite(max_value)) return {0, 1};
  const double raw = max_value / std::max(1, target - 1);
  const double power = std::pow(10, std::floor(std::log10(raw)));
  double step = power;
  for (double f : {1.0, 2.0, 5.0, 10.0}) {
    step = f * power;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (int i = 0;; ++i) {
    ticks.push_back(i * step);
    if (i * step >= max_value * (1 - 1e-12)) break;
  }
  return ticks;
}

std::string GroupedBarChart(const std::string& title,
                            const std::string& y_label,
                            const std::vector<BarPanel>& panels,
                            const std::vector<LegendEntry>& legend,
                            const std::optional<ReferenceLine>& reference) {
  constexpr double kBarW = 14, kGroupGap = 14, kPanelGap = 28, kPlotH = 260;
  // Room above the highest bar for its markers, pixels.
  constexpr double kMarksH = 24;
  double max_value = reference ? reference->value : 0;
  double max_marked = 0;  // highest bar top that carries a marker
  bool any_incomplete = false, any_collided = false;
  std::vector<double> panel_w;
  for (const BarPanel& panel : panels) {
    double w = kGroupGap;
    for (const BarGroup& g : panel.groups) {
      w += std::max<size_t>(1, g.bars.size()) * kBarW + kGroupGap;
      for (const Bar& b : g.bars) {
        const double top = b.missing ? 0 : b.value + b.error.value_or(0);
        max_value = std::max(max_value, top);
        any_incomplete |= !b.not_completed.empty();
        any_collided |= !b.collided.empty();
        if (!b.not_completed.empty() || !b.collided.empty()) {
          max_marked = std::max(max_marked, top);
        }
      }
    }
    panel_w.push_back(std::max(w, 80.0));
  }
  max_value = std::max(max_value, max_marked * kPlotH / (kPlotH - kMarksH));
  double plots_w = 0;
  for (double w : panel_w) plots_w += w;
  plots_w += kPanelGap * std::max<size_t>(0, panels.size() - 1);
  std::vector<std::pair<bool, const char*>> mark_legend;  // incomplete?, text
  if (any_incomplete) mark_legend.push_back({true, kIncompleteLegend});
  if (any_collided) mark_legend.push_back({false, kCollisionLegend});
  double width = std::max(kMarginLeft + plots_w + kMarginRight,
                          120.0 + 70 * legend.size());
  for (const auto& [incomplete, text] : mark_legend) {
    width = std::max(width, kMarginLeft + 18 + TextWidth(text, 11) + 8);
  }
  const double height = kMarginTop + kPlotH + kMarginBottom + 20 +
                        kLegendLineH * mark_legend.size();
  Svg svg(width, height);
  svg.Text(width / 2, 20, title, 15, "middle", "font-weight=\"bold\"");

  const std::vector<double> ticks = NiceTicks(max_value);
  const double top = ticks.back() > 0 ? ticks.back() : 1;
  const double y0 = kMarginTop + kPlotH;
  auto y_of = [&](double v) { return y0 - v / top * kPlotH; };
  for (double t : ticks) {
    svg.Line(kMarginLeft, y_of(t), kMarginLeft + plots_w, y_of(t), "#e0e0e0");
    svg.Text(kMarginLeft - 6, y_of(t) + 4, TickLabel(t), 11, "end");
  }
  svg.Line(kMarginLeft, kMarginTop, kMarginLeft, y0, "#000000");
  svg.Text(16, kMarginTop + kPlotH / 2, y_label, 12, "middle",
           absl::StrCat("transform=\"rotate(-90 16 ",
                        Num(kMarginTop + kPlotH / 2), ")\""));

  double x = kMarginLeft;
  for (size_t p = 0; p < panels.size(); ++p) {
    const BarPanel& panel = panels[p];
    if (!panel.title.empty()) {
      svg.Text(x + panel_w[p] / 2, kMarginTop - 8, panel.title, 12, "middle");
    }
    svg.Line(x, y0, x + panel_w[p], y0, "#000000");
    double gx = x + kGroupGap;
    for (const BarGroup& g : panel.groups) {
      const double gw = std::max<size_t>(1, g.bars.size()) * kBarW;
      for (size_t b = 0; b < g.bars.size(); ++b) {
        const Bar& bar = g.bars[b];
        const double bx = gx + b * kBarW;
        const double cx = bx + kBarW / 2;
        double mark_y = y0 - 8;
        if (bar.missing) {
          svg.Rect(bx + 1, y0 - 2, kBarW - 2, 2, "#bbbbbb",
                   MarkAttrs("missing", bar.cell));
        } else {
          mark_y = y_of(bar.value + bar.error.value_or(0)) - 8;
        }
        if (!bar.not_completed.empty()) {
          IncompleteMark(svg, cx, mark_y, bar.cell, bar.not_completed);
          mark_y -= 11;
        }
        if (!bar.collided.empty()) {
          CollisionMark(svg, cx, mark_y, bar.cell, bar.collided);
        }
        if (bar.missing) continue;
        svg.Rect(bx + 1, y_of(bar.value), kBarW - 2, y0 - y_of(bar.value),
                 bar.color,
                 absl::StrCat("class=\"bar\" data-cell=\"", XmlEscape(bar.cell),
                              "\" data-value=\"",
                              absl::StrFormat("%.6g", bar.value), "\""));
        if (bar.error && *bar.error > 0) {
          const double lo = std::max(0.0, bar.value - *bar.error);
          const double hi = bar.value + *bar.error;
          svg.Line(cx, y_of(lo), cx, y_of(hi), "#000000", 1, "class=\"error\"");
          svg.Line(cx - 3, y_of(hi), cx + 3, y_of(hi), "#000000");
          svg.Line(cx - 3, y_of(lo), cx + 3, y_of(lo), "#000000");
        }
      }
      svg.Text(gx + gw / 2, y0 + 16, g.label, 11, "middle");
      gx += gw + kGroupGap;
    }
    x += panel_w[p] + kPanelGap;
  }
  if (reference) {
    svg.Line(kMarginLeft, y_of(reference->value), kMarginLeft + plots_w,
             y_of(reference->value), "#b00020", 1,
             "stroke-dasharray=\"5 3\" class=\"reference\"");
    svg.Text(kMarginLeft + plots_w, y_of(reference->value) - 4,
             reference->label, 10, "end", "fill=\"#b00020\"");
  }
  double lx = kMarginLeft;
  const double ly = height - 22 - kLegendLineH * mark_legend.size();
  for (const LegendEntry& e : legend) {
    svg.Rect(lx, ly - 10, 12, 12, e.color);
    svg.Text(lx + 16, ly, e.name, 11);
    lx += 70;
  }
  double my = ly;
  for (const auto& [incomplete, text] : mark_legend) {
    my += kLegendLineH;
    if (incomplete) {
      IncompleteMark(svg, kMarginLeft + 6, my - 4, "", "");
    } else {
      CollisionMark(svg, kMarginLeft + 6, my - 4, "", "");
    }
    svg.Text(kMarginLeft + 18, my, text, 11, "start", "class=\"mark-legend\"");
  }
  return svg.Render();
}

std::string TimelineChart(const std::string& title, const std::string& subtitle,
                          const std::vector<TimelineRow>& rows, double x_min_s,
                          double x_max_s, const CellMarks& marks) {
  constexpr double kRowH = 26, kPlotW = 560, kLeft = 110;
  if (!(x_max_s > x_min_s)) x_max_s = x_min_s + 1;
  std::vector<std::pair<bool, std::string>> mark_legend;  // incomplete?, text
  if (!marks.not_completed.empty()) {
    mark_legend.push_back(
        {true, absl::StrCat("its cell: ", marks.not_completed,
                            "; the mission shown is one that completed")});
  }
  if (!marks.collided.empty()) {
    mark_legend.push_back({false, absl::StrCat("its cell: ", marks.collided)});
  }
  const double plot_h = std::max<size_t>(1, rows.size()) * kRowH;
  double width = kLeft + kPlotW + kMarginRight + 10;
  for (const auto& [incomplete, text] : mark_legend) {
    width = std::max(width, kLeft + 16 + TextWidth(text, 11) + 8);
  }
  const double height = kMarginTop + 16 + plot_h + kMarginBottom +
                        kLegendLineH * mark_legend.size();
  Svg svg(width, height);
  svg.Text(width / 2, 20, title, 15, "middle", "font-weight=\"bold\"");
  svg.Text(width / 2, 38, subtitle, 11, "middle", "fill=\"#444444\"");
  // The cell's markers at the top right corner of the plot.
  double mx = kLeft + kPlotW - 6;
  for (const auto& [incomplete, text] : mark_legend) {
    if (incomplete) {
      IncompleteMark(svg, mx, kMarginTop + 4, marks.cell, marks.not_completed);
    } else {
      CollisionMark(svg, mx, kMarginTop + 4, marks.cell, marks.collided);
    }
    mx -= 14;
  }
  const double top = kMarginTop + 16;
  auto x_of = [&](double t) {
    return kLeft + (std::clamp(t, x_min_s, x_max_s) - x_min_s) /
                       (x_max_s - x_min_s) * kPlotW;
  };
  // Ticks at round mission times inside the span.
  const std::vector<double> span_ticks = NiceTicks(x_max_s - x_min_s, 7);
  const double step = span_ticks.size() > 1 ? span_ticks[1] : 1;
  for (double t = std::ceil(x_min_s / step - 1e-9) * step; t <= x_max_s + 1e-9;
       t += step) {
    const double tx = x_of(t);
    svg.Line(tx, top, tx, top + plot_h, "#e8e8e8");
    svg.Text(tx, top + plot_h + 16, TickLabel(std::round(t * 10) / 10), 11,
             "middle");
  }
  svg.Line(kLeft, top + plot_h, kLeft + kPlotW, top + plot_h, "#000000");
  svg.Text(kLeft + kPlotW / 2, top + plot_h + 36, "mission time (simulated s)",
           12, "middle");
  for (size_t i = 0; i < rows.size(); ++i) {
    const TimelineRow& row = rows[i];
    const double y = top + i * kRowH + 5;
    svg.Text(kLeft - 8, y + 12, row.label, 11, "end");
    if (row.detected_s && row.ready_s) {
      svg.Rect(x_of(*row.detected_s), y,
               x_of(*row.ready_s) - x_of(*row.detected_s), kRowH - 10,
               "#c6d4e1", "class=\"observe\"");
    }
    if (row.ready_s) {
      const double end = row.covered_s ? *row.covered_s : x_max_s;
      svg.Rect(x_of(*row.ready_s), y, x_of(end) - x_of(*row.ready_s),
               kRowH - 10, row.covered_s ? "#1f5f99" : "#9aa7b3",
               absl::StrCat("class=\"bar\" data-cell=\"", XmlEscape(row.cell),
                            "\""));
    }
    for (double c : row.capture_s) {
      svg.Line(x_of(c), y - 2, x_of(c), y + kRowH - 8, "#f2a900", 1,
               "class=\"capture\"");
    }
  }
  const double ly = height - 14 - kLegendLineH * mark_legend.size();
  svg.Rect(kLeft, ly - 10, 12, 12, "#c6d4e1");
  svg.Text(kLeft + 16, ly, "detected to ready", 11);
  svg.Rect(kLeft + 140, ly - 10, 12, 12, "#1f5f99");
  svg.Text(kLeft + 156, ly, "ready to covered", 11);
  svg.Line(kLeft + 280, ly - 10, kLeft + 280, ly + 2, "#f2a900", 2);
  svg.Text(kLeft + 288, ly, "capture", 11);
  double my = ly;
  for (const auto& [incomplete, text] : mark_legend) {
    my += kLegendLineH;
    if (incomplete) {
      IncompleteMark(svg, kLeft + 6, my - 4, "", "");
    } else {
      CollisionMark(svg, kLeft + 6, my - 4, "", "");
    }
    svg.Text(kLeft + 16, my, text, 11, "start", "class=\"mark-legend\"");
  }
  return svg.Render();
}

}  // namespace simcov::study
