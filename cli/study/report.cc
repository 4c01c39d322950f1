#include "cli/study/report.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/time/time.h"
#include "cli/study/svg.h"
#include "cli/study/sweep.h"

namespace simcov::study {
namespace {

using storage::MissionRecord;
using storage::StudyCell;
using storage::Variant;

constexpr Variant kVariants[] = {Variant::kAD, Variant::kOB, Variant::kSB,
                                 Variant::kFP};

std::string VariantColor(Variant v) {
  switch (v) {
    case Variant::kAD:
      return "#1f5f99";
    case Variant::kOB:
      return "#e07b39";
    case Variant::kSB:
      return "#3c9d5d";
    case Variant::kFP:
      return "#8e6bb8";
  }
  return "#777777";
}

std::string Name(Variant v) { return std::string(storage::VariantName(v)); }

// The paper's camera at the 3 m safe distance (PAPER-NOTES: 554.3 px/m).
double DeltaMaxPxPerM() {
  return 1920.0 / (2 * 3.0 * std::tan(std::numbers::pi / 6));
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  return absl::StrCat("\"", absl::StrReplaceAll(s, {{"\"", "\"\""}}), "\"");
}

// Shortest text that reads back as exactly `v`.
std::string CsvNumber(double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, end);
}

std::string CsvOptional(const std::optional<double>& v) {
  return v ? CsvNumber(*v) : "";
}

std::string MdCell(const std::string& s) {
  return absl::StrReplaceAll(s, {{"|", "\\|"}, {"\n", " "}});
}

std::string MeanStd(const storage::Stat& s, const char* unit) {
  if (s.n == 0) return "–";
  return absl::StrFormat("%.1f ± %.1f%s (n=%d)", s.mean, s.stddev, unit, s.n);
}

std::string Rfc3339(storage::Timestamp t) {
  return absl::FormatTime("%Y-%m-%d %H:%M:%E0S UTC",
                          absl::FromUnixMicros(t.time_since_epoch().count()),
                          absl::UTCTimeZone());
}

// How a set of missions ended and their safety: the counts of StudyCell
// summed over the study's cells that `keep` accepts (the means are left
// empty).
template <class Keep>
StudyCell SumCells(const StudyData& d, Keep&& keep) {
  StudyCell sum;
  for (const StudyCell& c : d.summary.cells) {
    if (!keep(c)) continue;
    sum.runs += c.runs;
    sum.completed += c.completed;
    sum.time_limit += c.time_limit;
    sum.incomplete_coverage += c.incomplete_coverage;
    sum.failed += c.failed;
    sum.interrupted += c.interrupted;
    sum.with_collision += c.with_collision;
    sum.collisions += c.collisions;
    sum.collision_s += c.collision_s;
    sum.separation_violations += c.separation_violations;
    sum.object_distance_violations += c.object_distance_violations;
  }
  return sum;
}

// "2 of 10 missions did not complete (1 time limit, 1 incomplete
// coverage)"; empty when all completed.
std::string NotCompletedText(const StudyCell& c) {
  if (c.completed == c.runs) return "";
  std::vector<std::string> ends;
  for (const auto& [n, name] :
       {std::pair{c.time_limit, "time limit"},
        std::pair{c.incomplete_coverage, "incomplete coverage"},
        std::pair{c.failed, "failed"},
        std::pair{c.interrupted, "interrupted"}}) {
    if (n > 0) ends.push_back(absl::StrCat(n, " ", name));
  }
  return absl::StrCat(c.runs - c.completed, " of ", c.runs, " mission",
                      c.runs == 1 ? "" : "s", " did not complete (",
                      absl::StrJoin(ends, ", "), ")");
}

// "3 collisions in 2 of 10 missions, 4.2 s in contact"; empty without any.
std::string CollidedText(const StudyCell& c) {
  if (c.with_collision == 0) return "";
  return absl::StrFormat(
      "%d collision%s in %d of %d mission%s, %.1f s in contact", c.collisions,
      c.collisions == 1 ? "" : "s", c.with_collision, c.runs,
      c.runs == 1 ? "" : "s", c.collision_s);
}

// The cell of `d` with these coordinates; null when the study has none.
const StudyCell* FindCell(const StudyData& d, const std::string& scenario,
                          Variant v, int k, int m) {
  for (const StudyCell& c : d.summary.cells) {
    if (c.scenario == scenario && c.variant == v && c.k == k && c.drones == m) {
      return &c;
    }
  }
  return nullptr;
}

class Writer {
 public:
  explicit Writer(std::string dir) : dir_(std::move(dir)) {}
  absl::Status Write(const std::string& name, const std::string& text) {
    const std::string path = absl::StrCat(dir_, "/", name);
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) {
      return absl::InternalError(absl::StrCat("cannot write '", path, "'"));
    }
    written_.push_back(path);
    return absl::OkStatus();
  }
  std::vector<std::string> written() const { return written_; }

 private:
  std::string dir_;
  std::vector<std::string> written_;
};

std::string MissionsCsv(const StudyData& d) {
  std::string out =
      "id,uid,scenario,variant,k,m,run_index,seed,status,completed,"
      "mission_time_s,coverage_fraction,mean_delta_px_per_m,wall_time_s,"
      "planned_delta_px_per_m,agents_done_at_s,collisions,collision_s,"
      "separation_violations,object_distance_violations\n";
  for (const storage::MissionSummary& m : d.missions) {
    absl::StrAppend(
        &out, m.id, ",", m.uid, ",", CsvField(m.scenario), ",", Name(m.variant),
        ",", m.k, ",", m.drones, ",",
        m.run_index ? absl::StrCat(*m.run_index) : "", ",", m.seed, ",",
        storage::MissionStatusName(m.status), ",", m.completed ? 1 : 0, ",",
        CsvNumber(m.mission_time_s), ",", CsvNumber(m.coverage_fraction), ",",
        CsvOptional(m.mean_delta_px_per_m), ",", CsvNumber(m.wall_time_s), ",");
    absl::StrAppend(&out, CsvOptional(m.planned_delta_px_per_m), ",",
                    CsvOptional(m.agents_done_at_s), ",", m.collisions, ",",
                    CsvNumber(m.collision_s), ",", m.separation_violations, ",",
                    m.object_distance_violations, "\n");
  }
  return out;
}

std::string CellsCsv(const StudyData& d) {
  std::string out =
      "scenario,variant,k,m,runs,completed,mission_time_n,mission_time_mean_s,"
      "mission_time_std_s,delta_n,delta_mean_px_per_m,delta_std_px_per_m,"
      "time_limit,incomplete_coverage,failed,interrupted,"
      "missions_with_collision,collisions,collision_s,separation_violations,"
      "object_distance_violations\n";
  for (const StudyCell& c : d.summary.cells) {
    absl::StrAppend(&out, CsvField(c.scenario), ",", Name(c.variant), ",", c.k,
                    ",", c.drones, ",", c.runs, ",", c.completed, ",",
                    c.mission_time_s.n, ",", CsvNumber(c.mission_time_s.mean),
                    ",", CsvNumber(c.mission_time_s.stddev), ",",
                    c.mean_delta_px_per_m.n, ",",
                    CsvNumber(c.mean_delta_px_per_m.mean), ",",
                    CsvNumber(c.mean_delta_px_per_m.stddev), ",");
    absl::StrAppend(&out, c.time_limit, ",", c.incomplete_coverage, ",",
                    c.failed, ",", c.interrupted, ",", c.with_collision, ",",
                    c.collisions, ",", CsvNumber(c.collision_s), ",",
                    c.separation_violations, ",", c.object_distance_violations,
                    "\n");
  }
  return out;
}

std::string DeltaCsv(const StudyData& d) {
  std::string out = "variant,n,delta_mean_px_per_m,delta_std_px_per_m\n";
  for (const storage::VariantDelta& v : d.summary.delta_by_variant) {
    absl::StrAppend(&out, Name(v.variant), ",", v.mean_delta_px_per_m.n, ",",
                    CsvNumber(v.mean_delta_px_per_m.mean), ",",
                    CsvNumber(v.mean_delta_px_per_m.stddev), "\n");
  }
  return out;
}

std::string ObjectTimesCsv(const StudyData& d) {
  std::string out =
      "m,mission_id,run_index,shown,object,detected_at_s,ready_at_s,"
      "covered_at_s,coverage_time_s\n";
  for (const auto& [m, records] : d.fig7) {
    const MissionRecord* shown = RepresentativeMission(records);
    for (const MissionRecord& r : records) {
      for (const storage::ObjectTimes& o : r.objects) {
        std::optional<double> coverage;
        if (o.ready_at_s && o.covered_at_s) {
          coverage = *o.covered_at_s - *o.ready_at_s;
        }
        absl::StrAppend(
            &out, m, ",", r.id, ",",
            r.run_index ? absl::StrCat(*r.run_index) : "", ",",
            &r == shown ? 1 : 0, ",", CsvField(o.id), ",",
            CsvOptional(o.detected_at_s), ",", CsvOptional(o.ready_at_s), ",",
            CsvOptional(o.covered_at_s), ",", CsvOptional(coverage), "\n");
      }
    }
  }
  return out;
}

// Mean and sample standard deviation of the per-mission exploration time
// per drone, completed missions of each Fig. 7 m.
std::map<int, storage::Stat> ExplorationStats(const StudyData& d) {
  std::map<int, storage::Stat> out;
  for (const auto& [m, records] : d.fig7) {
    std::vector<double> values;
    for (const MissionRecord& r : records) {
      if (r.completed) values.push_back(MeanExploreSPerDrone(r));
    }
    if (values.empty()) continue;
    storage::Stat s;
    s.n = values.size();
    for (double v : values) s.mean += v;
    s.mean /= values.size();
    if (values.size() > 1) {
      double ss = 0;
      for (double v : values) ss += (v - s.mean) * (v - s.mean);
      s.stddev = std::sqrt(ss / (values.size() - 1));
    }
    out[m] = s;
  }
  return out;
}

std::string ExplorationCsv(const std::map<int, storage::Stat>& stats) {
  std::string out = "m,missions,explore_mean_s_per_drone,explore_std_s\n";
  for (const auto& [m, s] : stats) {
    absl::StrAppend(&out, m, ",", s.n, ",", CsvNumber(s.mean), ",",
                    CsvNumber(s.stddev), "\n");
  }
  return out;
}

std::vector<LegendEntry> VariantLegend() {
  std::vector<LegendEntry> legend;
  for (Variant v : kVariants) legend.push_back({Name(v), VariantColor(v)});
  return legend;
}

// A bar of the mean of `stat` (over completed missions) for missions whose
// ends and safety `counts` sums up: marked when not every one completed or
// one had a collision; `missing` (markers only) when none completed.
Bar StatBar(Variant v, const storage::Stat& stat, const StudyCell& counts,
            std::string cell) {
  return {.label = Name(v),
          .value = stat.mean,
          .error = stat.stddev,
          .color = VariantColor(v),
          .cell = std::move(cell),
          .note = absl::StrCat("n = ", stat.n),
          .missing = stat.n == 0,
          .not_completed = NotCompletedText(counts),
          .collided = CollidedText(counts)};
}

// Fig. 6a/6b: one panel per m, groups by k, one bar per variant; a cell
// without a completed mission keeps its place, with its markers only.
std::string MissionTimeFigure(const StudyData& d, const std::string& scenario,
                              const std::string& title) {
  std::set<int> ms, ks;
  for (const StudyCell& c : d.summary.cells) {
    if (c.scenario == scenario) {
      ms.insert(c.drones);
      ks.insert(c.k);
    }
  }
  std::vector<BarPanel> panels;
  for (int m : ms) {
    BarPanel panel;
    panel.title = absl::StrCat("m = ", m);
    for (int k : ks) {
      BarGroup group;
      group.label = absl::StrCat("k=", k);
      for (Variant v : kVariants) {
        if (const StudyCell* c = FindCell(d, scenario, v, k, m)) {
          group.bars.push_back(StatBar(
              v, c->mission_time_s, *c,
              absl::StrCat(scenario, " ", Name(v), " k=", k, " m=", m)));
        }
      }
      if (!group.bars.empty()) panel.groups.push_back(std::move(group));
    }
    panels.push_back(std::move(panel));
  }
  return GroupedBarChart(title,
                         "mean mission time ± std, completed missions (s)",
                         panels, VariantLegend());
}

std::string DeltaFigure(const StudyData& d) {
  BarPanel panel;
  for (Variant v : kVariants) {
    const StudyCell counts =
        SumCells(d, [v](const StudyCell& c) { return c.variant == v; });
    if (counts.runs == 0) continue;
    storage::Stat stat;
    for (const storage::VariantDelta& vd : d.summary.delta_by_variant) {
      if (vd.variant == v) stat = vd.mean_delta_px_per_m;
    }
    panel.groups.push_back(
        {.label = Name(v), .bars = {StatBar(v, stat, counts, Name(v))}});
  }
  return GroupedBarChart(
      "Fig. 6c: pixel resolution δ achieved on the true surfaces, by variant",
      "mean δ ± std, completed missions (px/m)", {panel}, VariantLegend(),
      ReferenceLine{DeltaMaxPxPerM(),
                    absl::StrFormat("δ_max %.1f px/m", DeltaMaxPxPerM())});
}

std::string TimelineFigure(const MissionRecord& r, const std::string& title,
                           const CellMarks& marks) {
  const double tick_s = TickSeconds(r);
  std::vector<TimelineRow> rows;
  double x_min = r.mission_time_s;
  for (const storage::ObjectTimes& o : r.objects) {
    TimelineRow row;
    row.label = o.id;
    row.detected_s = o.detected_at_s;
    row.ready_s = o.ready_at_s;
    row.covered_s = o.covered_at_s;
    row.cell = o.id;
    for (const storage::Capture& c : r.captures) {
      if (c.valid && c.object_id == o.id)
        row.capture_s.push_back(c.tick * tick_s);
    }
    if (o.detected_at_s) x_min = std::min(x_min, *o.detected_at_s);
    rows.push_back(std::move(row));
  }
  if (x_min >= r.mission_time_s) x_min = 0;
  return TimelineChart(
      title,
      absl::StrFormat("mission %d, run %d, seed %d: %.1f s; %s", r.id,
                      r.run_index.value_or(-1), r.seed, r.mission_time_s,
                      "x from the first detection to the mission end"),
      rows, x_min, r.mission_time_s, marks);
}

// The markers of the Fig. 7 cell of m (scenario A, AD, k = fig7_k).
CellMarks Fig7Marks(const StudyData& d, const ReportOptions& o, int m) {
  CellMarks marks;
  marks.cell = absl::StrCat(o.scenario_a, " AD k=", o.fig7_k, " m=", m);
  if (const StudyCell* c =
          FindCell(d, o.scenario_a, Variant::kAD, o.fig7_k, m)) {
    marks.not_completed = NotCompletedText(*c);
    marks.collided = CollidedText(*c);
  }
  return marks;
}

// Fig. 7e: one bar per m of the Fig. 7 cells that hold missions.
std::string ExplorationFigure(const StudyData& d,
                              const std::map<int, storage::Stat>& stats,
                              const ReportOptions& o) {
  BarPanel panel;
  for (const auto& [m, records] : d.fig7) {
    auto it = stats.find(m);
    const storage::Stat s = it == stats.end() ? storage::Stat{} : it->second;
    const StudyCell* c = FindCell(d, o.scenario_a, Variant::kAD, o.fig7_k, m);
    Bar bar =
        StatBar(Variant::kAD, s, c ? *c : StudyCell{}, absl::StrCat("m=", m));
    panel.groups.push_back({.label = absl::StrCat("m=", m), .bars = {bar}});
  }
  return GroupedBarChart(
      absl::StrCat("Fig. 7e: exploration time per drone (scenario A, AD, k = ",
                   o.fig7_k, ")"),
      "mean exploration per drone ± std, completed missions (s)", {panel}, {});
}

std::string ReportMarkdown(const StudyData& d, const ReportOptions& o,
                           const std::vector<ClaimResult>& claims,
                           const std::vector<std::string>& figures,
                           const std::vector<std::string>& missing) {
  std::map<storage::MissionStatus, int> by_status;
  double wall_sum = 0;
  std::optional<storage::Timestamp> first, last;
  for (const storage::MissionSummary& m : d.missions) {
    ++by_status[m.status];
    wall_sum += m.wall_time_s;
    const auto end =
        m.started_at +
        std::chrono::microseconds(static_cast<int64_t>(m.wall_time_s * 1e6));
    if (!first || m.started_at < *first) first = m.started_at;
    if (!last || end > *last) last = end;
  }
  std::string md = absl::StrCat("# Study `", o.study, "`\n\n");
  std::vector<std::string> statuses;
  for (const auto& [s, n] : by_status) {
    statuses.push_back(absl::StrCat(n, " ", storage::MissionStatusName(s)));
  }
  absl::StrAppend(&md, d.missions.size(), " missions in ",
                  d.summary.cells.size(), " cells (",
                  statuses.empty() ? "none" : absl::StrJoin(statuses, ", "),
                  ").");
  if (first) {
    absl::StrAppend(
        &md, " Mission wall time summed: ", FormatDuration(wall_sum),
        "; first start ", Rfc3339(*first), ", last end ", Rfc3339(*last), ".");
  }
  if (by_status.count(storage::MissionStatus::kIncompleteCoverage)) {
    absl::StrAppend(&md,
                    " `incomplete_coverage`: the agents ended the mission "
                    "believing every object covered, the world's truth says "
                    "otherwise.");
  }
  absl::StrAppend(
      &md,
      "\n\nMeans and standard deviations are over the completed missions "
      "of a cell; a cell enters a comparison with at least two completed "
      "missions. Scenario A is `",
      o.scenario_a, "`, scenario B `", o.scenario_b,
      "`. Differences \"by more than two standard errors\" use Welch's t. "
      "δ is the resolution achieved on the true surfaces.\n\n");

  absl::StrAppend(&md, "## Claims of Sec. 5.2\n\n",
                  "| # | claim | test | our numbers | verdict |\n",
                  "|---|---|---|---|---|\n");
  for (const ClaimResult& c : claims) {
    absl::StrAppend(&md, "| ", c.id, " | ", MdCell(c.claim), " | ",
                    MdCell(c.test), " | ", MdCell(c.numbers), " | **",
                    VerdictName(c.verdict), "** |\n");
  }
  std::map<Verdict, int> tally;
  for (const ClaimResult& c : claims) ++tally[c.verdict];
  std::vector<std::string> t;
  for (const auto& [v, n] : tally)
    t.push_back(absl::StrCat(n, " ", VerdictName(v)));
  absl::StrAppend(&md, "\n", absl::StrJoin(t, ", "), ".\n\n## Figures\n\n");
  absl::StrAppend(
      &md,
      "Bars are means over completed missions. A triangle marks a cell "
      "(Fig. 7a–d: the cell of the mission shown) holding missions that did "
      "not complete, alone at the axis when none did; a diamond a cell whose "
      "missions had a collision. Counts: the tables below.\n\n");
  for (const std::string& f : figures) {
    absl::StrAppend(&md, "![", f, "](", f, ")\n\n");
  }
  for (const std::string& m : missing) absl::StrAppend(&md, "- ", m, "\n");
  if (!missing.empty()) md += "\n";

  // How the missions of each cell ended; failed and interrupted columns
  // only when the study has such missions.
  const StudyCell all = SumCells(d, [](const StudyCell&) { return true; });
  const bool failed = all.failed > 0, interrupted = all.interrupted > 0;
  absl::StrAppend(
      &md,
      "## Mission time and δ by cell (Fig. 6a/6b)\n\n"
      "How each cell's missions ended, and the mean ± std of mission time "
      "and δ over its **completed** missions.\n\n"
      "| scenario | variant | k | m | runs | completed | time limit | "
      "incomplete coverage | ",
      failed ? "failed | " : "", interrupted ? "interrupted | " : "",
      "mission time (completed) | δ (completed) |\n|---|---|---|---|---|---|"
      "---|---|",
      failed ? "---|" : "", interrupted ? "---|" : "", "---|---|\n");
  for (const StudyCell& c : d.summary.cells) {
    absl::StrAppend(&md, "| ", MdCell(c.scenario), " | ", Name(c.variant),
                    " | ", c.k, " | ", c.drones, " | ", c.runs, " | ",
                    c.completed, " | ", c.time_limit, " | ",
                    c.incomplete_coverage, " | ");
    if (failed) absl::StrAppend(&md, c.failed, " | ");
    if (interrupted) absl::StrAppend(&md, c.interrupted, " | ");
    absl::StrAppend(&md, MeanStd(c.mission_time_s, " s"), " | ",
                    MeanStd(c.mean_delta_px_per_m, " px/m"), " |\n");
  }

  absl::StrAppend(
      &md,
      "\n## Safety by cell\n\n"
      "Over every mission of the cell, whatever its end. A collision is a "
      "contact of a drone with a building, an obstacle or another drone; a "
      "separation violation two drones closer than 3 m; an object-distance "
      "violation a drone closer than 3 m to a building or obstacle. Each "
      "counts once per episode, however long it lasts; contact time sums "
      "the time drones spent in contact.\n\n"
      "| scenario | variant | k | m | runs | missions with a collision | "
      "collisions | contact time (s) | separation violations | "
      "object-distance violations |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  auto safety_row = [&md](const std::string& cell, const StudyCell& c) {
    absl::StrAppend(&md, cell, " | ", c.runs, " | ", c.with_collision, " | ",
                    c.collisions, " | ", absl::StrFormat("%.1f", c.collision_s),
                    " | ", c.separation_violations, " | ",
                    c.object_distance_violations, " |\n");
  };
  for (const StudyCell& c : d.summary.cells) {
    safety_row(absl::StrCat("| ", MdCell(c.scenario), " | ", Name(c.variant),
                            " | ", c.k, " | ", c.drones),
               c);
  }
  safety_row("| **all** | | |", all);
  absl::StrAppend(&md,
                  "\nTables: `missions.csv`, `fig6_cells.csv`, "
                  "`fig6c_delta.csv`, `fig7_object_times.csv`, "
                  "`fig7e_exploration.csv`.\n");
  return md;
}

}  // namespace

absl::Status ReportOptions::Validate() const {
  if (study.empty()) return absl::InvalidArgumentError("--study is required");
  if (out_dir.empty()) return absl::InvalidArgumentError("--out is required");
  if (fig7_k < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("fig7_k must be >= 1, got ", fig7_k));
  }
  return absl::OkStatus();
}

absl::StatusOr<StudyData> LoadStudyData(storage::Store& store,
                                        const ReportOptions& o) {
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  StudyData d;
  absl::StatusOr<storage::StudySummary> summary = store.SummariseStudy(o.study);
  if (!summary.ok()) return summary.status();
  d.summary = *std::move(summary);
  storage::MissionFilter filter;
  filter.study = o.study;
  filter.limit = 1000;
  while (true) {
    absl::StatusOr<storage::MissionPage> page = store.ListMissions(filter);
    if (!page.ok()) return page.status();
    for (auto& m : page->missions) d.missions.push_back(std::move(m));
    filter.offset += filter.limit;
    if (page->missions.empty() || filter.offset >= page->total) break;
  }
  std::sort(d.missions.begin(), d.missions.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
  const std::set<int> fig7_m(o.fig7_drones.begin(), o.fig7_drones.end());
  for (const storage::MissionSummary& m : d.missions) {
    if (m.scenario != o.scenario_a || m.variant != Variant::kAD ||
        m.k != o.fig7_k || !fig7_m.count(m.drones)) {
      continue;
    }
    absl::StatusOr<MissionRecord> record = store.GetMission(m.id);
    if (!record.ok()) return record.status();
    d.fig7[m.drones].push_back(*std::move(record));
  }
  for (auto& [m, records] : d.fig7) {
    std::sort(records.begin(), records.end(), [](const auto& a, const auto& b) {
      return std::tie(a.run_index, a.id) < std::tie(b.run_index, b.id);
    });
  }
  return d;
}

absl::StatusOr<std::vector<std::string>> WriteReport(const StudyData& d,
                                                     const ReportOptions& o) {
  if (absl::Status s = o.Validate(); !s.ok()) return s;
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) {
    return absl::InternalError(
        absl::StrCat("cannot create '", o.out_dir, "': ", ec.message()));
  }
  Writer w(o.out_dir);
  std::vector<std::string> figures, missing;
  auto write = [&](const std::string& name, const std::string& text) {
    return w.Write(name, text);
  };
  if (auto s = write("missions.csv", MissionsCsv(d)); !s.ok()) return s;
  if (auto s = write("fig6_cells.csv", CellsCsv(d)); !s.ok()) return s;
  if (auto s = write("fig6c_delta.csv", DeltaCsv(d)); !s.ok()) return s;
  if (auto s = write("fig7_object_times.csv", ObjectTimesCsv(d)); !s.ok())
    return s;
  const std::map<int, storage::Stat> exploration = ExplorationStats(d);
  if (auto s = write("fig7e_exploration.csv", ExplorationCsv(exploration));
      !s.ok()) {
    return s;
  }

  std::set<std::string> scenarios;
  for (const StudyCell& c : d.summary.cells) scenarios.insert(c.scenario);
  for (const std::string& scenario : scenarios) {
    std::string file, title;
    if (scenario == o.scenario_a) {
      file = "fig6a.svg";
      title = "Fig. 6a: mission time, scenario A";
    } else if (scenario == o.scenario_b) {
      file = "fig6b.svg";
      title = "Fig. 6b: mission time, scenario B";
    } else {
      std::string safe = scenario;
      for (char& c : safe) {
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-') c = '_';
      }
      file = absl::StrCat("fig6_", safe, ".svg");
      title = absl::StrCat("Mission time, ", scenario);
    }
    if (auto s = write(file, MissionTimeFigure(d, scenario, title)); !s.ok())
      return s;
    figures.push_back(file);
  }
  if (!scenarios.count(o.scenario_a)) {
    missing.push_back(
        absl::StrCat("Fig. 6a: no missions of `", o.scenario_a, "`"));
  }
  if (!scenarios.count(o.scenario_b)) {
    missing.push_back(
        absl::StrCat("Fig. 6b: no missions of `", o.scenario_b, "`"));
  }
  if (auto s = write("fig6c.svg", DeltaFigure(d)); !s.ok()) return s;
  figures.push_back("fig6c.svg");

  for (size_t i = 0; i < o.fig7_drones.size(); ++i) {
    const int m = o.fig7_drones[i];
    const std::string letter(1,
                             static_cast<char>('a' + std::min<size_t>(i, 25)));
    const std::string file = absl::StrCat("fig7", letter, ".svg");
    auto it = d.fig7.find(m);
    const MissionRecord* shown =
        it == d.fig7.end() ? nullptr : RepresentativeMission(it->second);
    const CellMarks marks = Fig7Marks(d, o, m);
    if (shown == nullptr) {
      missing.push_back(
          absl::StrCat("Fig. 7", letter,
                       ": no completed mission of scenario A, "
                       "AD, k = ",
                       o.fig7_k, ", m = ", m,
                       marks.not_completed.empty()
                           ? ""
                           : absl::StrCat(" (", marks.not_completed, ")")));
      continue;
    }
    const std::string title = absl::StrCat(
        "Fig. 7", letter, ": object coverage, scenario A, AD, k = ", o.fig7_k,
        ", m = ", m);
    if (auto s = write(file, TimelineFigure(*shown, title, marks)); !s.ok()) {
      return s;
    }
    figures.push_back(file);
  }
  if (!d.fig7.empty()) {
    if (auto s = write("fig7e.svg", ExplorationFigure(d, exploration, o));
        !s.ok()) {
      return s;
    }
    figures.push_back("fig7e.svg");
  }
  if (exploration.empty()) {
    missing.push_back("Fig. 7e: no completed mission of the Fig. 7 cells");
  }

  const std::vector<ClaimResult> claims = EvaluateClaims(d, o);
  if (auto s =
          write("report.md", ReportMarkdown(d, o, claims, figures, missing));
      !s.ok()) {
    return s;
  }
  return w.written();
}

}  // namespace simcov::study
