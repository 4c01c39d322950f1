// Claim evaluation of report.h: every verdict is computed from the study's
// numbers with the rule its `test` text states.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "cli/study/report.h"
#include "nlohmann/json.hpp"

namespace simcov::study {
namespace {

using storage::Stat;
using storage::StudyCell;
using storage::Variant;

// A cell takes part in comparisons with at least this many completed runs.
constexpr int64_t kMinRuns = 2;

using CellKey =
    std::tuple<std::string, Variant, int, int>;  // scenario, v, k, m

std::map<CellKey, const StudyCell*> IndexCells(const StudyData& data) {
  std::map<CellKey, const StudyCell*> cells;
  for (const StudyCell& c : data.summary.cells) {
    if (c.mission_time_s.n >= kMinRuns) {
      cells[{c.scenario, c.variant, c.k, c.drones}] = &c;
    }
  }
  return cells;
}

const StudyCell* Find(const std::map<CellKey, const StudyCell*>& cells,
                      const std::string& scenario, Variant v, int k, int m) {
  auto it = cells.find({scenario, v, k, m});
  return it == cells.end() ? nullptr : it->second;
}

ClaimResult MakeClaim(std::string id, std::string claim, std::string test) {
  ClaimResult r;
  r.id = std::move(id);
  r.claim = std::move(claim);
  r.test = std::move(test);
  return r;
}

// Welch's t of a - b (positive when a is larger); +-inf for a difference
// with zero spread.
double WelchT(const Stat& a, const Stat& b) {
  const double se =
      std::sqrt(a.stddev * a.stddev / a.n + b.stddev * b.stddev / b.n);
  const double diff = a.mean - b.mean;
  if (se == 0) return diff == 0 ? 0 : std::copysign(INFINITY, diff);
  return diff / se;
}

std::string Name(Variant v) { return std::string(storage::VariantName(v)); }

std::string Letter(const ReportOptions& o, const std::string& scenario) {
  if (scenario == o.scenario_a) return "A";
  if (scenario == o.scenario_b) return "B";
  return scenario;
}

// Share-of-comparisons verdict: all hold -> matched, more than half ->
// partly, otherwise not matched; none -> not enough data.
Verdict ShareVerdict(int held, int total) {
  if (total == 0) return Verdict::kNotEnoughData;
  if (held == total) return Verdict::kMatched;
  if (2 * held > total) return Verdict::kPartly;
  return Verdict::kNotMatched;
}

std::string Failing(const std::vector<std::string>& items) {
  if (items.empty()) return "";
  std::vector<std::string> shown(
      items.begin(), items.begin() + std::min<size_t>(6, items.size()));
  std::string out = absl::StrCat("; not holding: ", absl::StrJoin(shown, "; "));
  if (items.size() > shown.size()) {
    absl::StrAppend(&out, "; and ", items.size() - shown.size(), " more");
  }
  return out;
}

// Claim 1: mission time grows with k.
ClaimResult GrowsWithK(const StudyData& data, const ReportOptions& o) {
  ClaimResult r =
      MakeClaim("1", "Mission time grows with k.",
                "For every scenario, variant and m, each step to the "
                "next larger k in the study must raise the mean "
                "mission time.");
  const auto cells = IndexCells(data);
  std::map<std::tuple<std::string, Variant, int>,
           std::map<int, const StudyCell*>>
      series;
  for (const auto& [key, cell] : cells) {
    const auto& [scenario, v, k, m] = key;
    series[{scenario, v, m}][k] = cell;
  }
  int steps = 0, held = 0, clear = 0;
  std::vector<std::string> failing;
  for (const auto& [key, by_k] : series) {
    const StudyCell* prev = nullptr;
    for (const auto& [k, cell] : by_k) {
      if (prev != nullptr) {
        ++steps;
        const double t = WelchT(cell->mission_time_s, prev->mission_time_s);
        if (cell->mission_time_s.mean > prev->mission_time_s.mean) {
          ++held;
          if (t > 2) ++clear;
        } else {
          failing.push_back(absl::StrFormat(
              "%s %s m=%d k=%d→%d %.1f→%.1f s", Letter(o, std::get<0>(key)),
              Name(std::get<1>(key)), std::get<2>(key), prev->k, k,
              prev->mission_time_s.mean, cell->mission_time_s.mean));
        }
      }
      prev = cell;
    }
  }
  r.numbers =
      absl::StrCat(held, " of ", steps, " steps in k raise the mean (", clear,
                   " by more than two standard errors)", Failing(failing));
  r.verdict = ShareVerdict(held, steps);
  return r;
}

// Claims 2a/2b: SB vs OB in the named cells.
ClaimResult SbVersusOb(const StudyData& data, const ReportOptions& o,
                       bool sb_wins) {
  ClaimResult r;
  if (sb_wins) {
    r.id = "2a";
    r.claim =
        "SB beats OB when drones are many relative to unassigned tasks "
        "(scenario A for k = 1, 2; B for k = 1).";
    r.test =
        "Mean mission time of SB below OB in the cells A k=1, A k=2, "
        "B k=1, for every m.";
  } else {
    r.id = "2b";
    r.claim = "OB beats SB when few tasks remain relative to drones.";
    r.test =
        "Read as the other cells of Fig. 6 (A k=3, B k=2, B k=3): mean "
        "mission time of OB below SB, for every m.";
  }
  std::vector<std::pair<std::string, int>> where =
      sb_wins ? std::vector<std::pair<std::string, int>>{{o.scenario_a, 1},
                                                         {o.scenario_a, 2},
                                                         {o.scenario_b, 1}}
              : std::vector<std::pair<std::string, int>>{
                    {o.scenario_a, 3}, {o.scenario_b, 2}, {o.scenario_b, 3}};
  const auto cells = IndexCells(data);
  int total = 0, held = 0, clear = 0;
  std::vector<std::string> failing;
  for (const auto& [scenario, k] : where) {
    for (const StudyCell& c : data.summary.cells) {
      if (c.scenario != scenario || c.k != k || c.variant != Variant::kSB) {
        continue;
      }
      const StudyCell* sb = Find(cells, scenario, Variant::kSB, k, c.drones);
      const StudyCell* ob = Find(cells, scenario, Variant::kOB, k, c.drones);
      if (sb == nullptr || ob == nullptr) continue;
      ++total;
      const StudyCell* winner = sb_wins ? sb : ob;
      const StudyCell* loser = sb_wins ? ob : sb;
      if (winner->mission_time_s.mean < loser->mission_time_s.mean) {
        ++held;
        if (WelchT(loser->mission_time_s, winner->mission_time_s) > 2) ++clear;
      } else {
        failing.push_back(absl::StrFormat(
            "%s k=%d m=%d SB %.1f vs OB %.1f s", Letter(o, scenario), k,
            c.drones, sb->mission_time_s.mean, ob->mission_time_s.mean));
      }
    }
  }
  r.numbers = absl::StrCat(
      sb_wins ? "SB" : "OB", " faster in ", held, " of ", total, " cells (",
      clear, " by more than two standard errors)", Failing(failing));
  r.verdict = ShareVerdict(held, total);
  return r;
}

// Claim 3a: AD has the shortest mission time.
ClaimResult AdShortest(const StudyData& data, const ReportOptions& o) {
  ClaimResult r =
      MakeClaim("3a", "AD has the shortest mission time of the variants.",
                "In every (scenario, k, m) cell with AD and another "
                "variant, AD's mean mission time is the lowest.");
  const auto cells = IndexCells(data);
  int total = 0, held = 0;
  std::vector<std::string> failing;
  for (const auto& [key, ad] : cells) {
    const auto& [scenario, v, k, m] = key;
    if (v != Variant::kAD) continue;
    const StudyCell* best = nullptr;
    for (Variant other : {Variant::kOB, Variant::kSB, Variant::kFP}) {
      const StudyCell* c = Find(cells, scenario, other, k, m);
      if (c && (!best || c->mission_time_s.mean < best->mission_time_s.mean)) {
        best = c;
      }
    }
    if (best == nullptr) continue;
    ++total;
    if (ad->mission_time_s.mean <= best->mission_time_s.mean) {
      ++held;
    } else {
      failing.push_back(
          absl::StrFormat("%s k=%d m=%d AD %.1f vs %s %.1f s",
                          Letter(o, scenario), k, m, ad->mission_time_s.mean,
                          Name(best->variant), best->mission_time_s.mean));
    }
  }
  r.numbers = absl::StrCat("AD fastest in ", held, " of ", total, " cells",
                           Failing(failing));
  r.verdict = ShareVerdict(held, total);
  return r;
}

// Claim 3b: AD reaches a higher δ than OB, SB and FP.
ClaimResult AdDelta(const StudyData& data) {
  ClaimResult r =
      MakeClaim("3b", "AD reaches a higher δ than OB, SB and FP.",
                "Mean δ achieved on the true surfaces over the completed "
                "missions of each variant (Fig. 6c): AD's must exceed each "
                "other variant's.");
  std::optional<Stat> ad;
  std::vector<std::pair<Variant, Stat>> others;
  std::vector<std::string> parts;
  for (const storage::VariantDelta& d : data.summary.delta_by_variant) {
    if (d.mean_delta_px_per_m.n < kMinRuns) continue;
    parts.push_back(absl::StrFormat("%s %.1f ± %.1f px/m (n=%d)",
                                    Name(d.variant), d.mean_delta_px_per_m.mean,
                                    d.mean_delta_px_per_m.stddev,
                                    d.mean_delta_px_per_m.n));
    if (d.variant == Variant::kAD) {
      ad = d.mean_delta_px_per_m;
    } else {
      others.emplace_back(d.variant, d.mean_delta_px_per_m);
    }
  }
  r.numbers = parts.empty() ? "no variant with two completed missions"
                            : absl::StrJoin(parts, ", ");
  if (!ad || others.empty()) {
    r.verdict = Verdict::kNotEnoughData;
    return r;
  }
  int held = 0;
  for (const auto& [v, s] : others) held += ad->mean > s.mean ? 1 : 0;
  r.verdict = held == static_cast<int>(others.size()) ? Verdict::kMatched
              : held > 0                              ? Verdict::kPartly
                                                      : Verdict::kNotMatched;
  return r;
}

// Claims 4a-c: FP against OB by k.
ClaimResult FpVersusOb(const StudyData& data, const ReportOptions& o, int k) {
  ClaimResult r;
  r.id = k == 1 ? "4a" : k == 2 ? "4b" : "4c";
  r.claim = k == 1   ? "FP equals OB at k = 1."
            : k == 2 ? "FP is slightly worse than OB at k = 2."
                     : "FP is much worse than OB at k = 3 (teams explore "
                       "together).";
  r.test = k == 1   ? "Mean of FP/OB mission-time ratios over the k = 1 cells "
                      "within 0.90..1.10."
           : k == 2 ? "Mean FP/OB ratio over the k = 2 cells in (1.00, 1.25]."
                    : "Mean FP/OB ratio over the k = 3 cells above 1.25.";
  const auto cells = IndexCells(data);
  std::vector<double> ratios;
  std::vector<std::string> parts;
  for (const auto& [key, fp] : cells) {
    const auto& [scenario, v, ck, m] = key;
    if (v != Variant::kFP || ck != k) continue;
    const StudyCell* ob = Find(cells, scenario, Variant::kOB, k, m);
    if (ob == nullptr || ob->mission_time_s.mean <= 0) continue;
    const double ratio = fp->mission_time_s.mean / ob->mission_time_s.mean;
    ratios.push_back(ratio);
    parts.push_back(
        absl::StrFormat("%s m=%d %.2f", Letter(o, scenario), m, ratio));
  }
  if (ratios.empty()) {
    r.numbers = absl::StrCat("no k = ", k, " cell with both FP and OB");
    r.verdict = Verdict::kNotEnoughData;
    return r;
  }
  double mean = 0;
  for (double x : ratios) mean += x;
  mean /= ratios.size();
  r.numbers = absl::StrFormat("mean FP/OB ratio %.2f over %d cells (%s)", mean,
                              static_cast<int>(ratios.size()),
                              absl::StrJoin(parts, ", "));
  const bool holds = k == 1   ? mean >= 0.90 && mean <= 1.10
                     : k == 2 ? mean > 1.0 && mean <= 1.25
                              : mean > 1.25;
  r.verdict = holds ? Verdict::kMatched : Verdict::kNotMatched;
  return r;
}

// Claims 5a-c: the coverage timelines of Fig. 7.
std::vector<ClaimResult> Timelines(const StudyData& data,
                                   const ReportOptions& o) {
  ClaimResult seq = MakeClaim(
      "5a",
      absl::StrCat("With m = k = ", o.fig7_k,
                   " objects are covered one after "
                   "another."),
      absl::StrCat("Scenario A, AD, k = ", o.fig7_k, ", m = ", o.fig7_k,
                   ": in every completed mission no two objects are being "
                   "covered (first to last valid capture) at once."));
  ClaimResult par = MakeClaim(
      "5b", absl::StrCat("With m > k objects are covered in parallel."),
      absl::StrCat("Scenario A, AD, k = ", o.fig7_k,
                   ", each m > k: in more than half of the completed "
                   "missions two or more objects are being covered at "
                   "once."));
  ClaimResult intr = MakeClaim(
      "5c",
      "Coverage of an object can be interrupted when too few drones "
      "are free.",
      absl::StrFormat(
          "Scenario A, AD, k = %d, m > k: some object has a pause of more "
          "than %.0f s between two consecutive valid captures.",
          o.fig7_k, kInterruptionGapS));

  auto completed = [](const std::vector<storage::MissionRecord>& v) {
    std::vector<const storage::MissionRecord*> out;
    for (const auto& r : v) {
      if (r.completed) out.push_back(&r);
    }
    return out;
  };
  // 5a.
  if (auto it = data.fig7.find(o.fig7_k); it != data.fig7.end()) {
    const auto missions = completed(it->second);
    int sequential = 0;
    for (const auto* m : missions) {
      sequential += AnalyseCoverage(*m).max_parallel <= 1 ? 1 : 0;
    }
    seq.numbers = absl::StrCat("sequential in ", sequential, " of ",
                               missions.size(), " completed missions");
    seq.verdict = ShareVerdict(sequential, static_cast<int>(missions.size()));
  } else {
    seq.numbers = "no missions of that cell";
  }
  // 5b and 5c.
  int m_values = 0, m_parallel_most = 0, m_parallel_any = 0;
  int interrupted_missions = 0, missions_total = 0;
  double longest = 0;
  std::vector<std::string> per_m;
  for (const auto& [m, records] : data.fig7) {
    if (m <= o.fig7_k) continue;
    const auto missions = completed(records);
    if (missions.empty()) continue;
    ++m_values;
    int parallel = 0, interrupted = 0;
    for (const auto* r : missions) {
      const CoverageShape shape = AnalyseCoverage(*r);
      parallel += shape.max_parallel >= 2 ? 1 : 0;
      interrupted += shape.interrupted > 0 ? 1 : 0;
      longest = std::max(longest, shape.longest_pause_s);
    }
    missions_total += missions.size();
    interrupted_missions += interrupted;
    if (2 * parallel > static_cast<int>(missions.size())) ++m_parallel_most;
    if (parallel > 0) ++m_parallel_any;
    per_m.push_back(
        absl::StrFormat("m=%d: parallel in %d of %d, interrupted "
                        "in %d",
                        m, parallel, missions.size(), interrupted));
  }
  if (m_values == 0) {
    par.numbers = intr.numbers = "no completed missions with m > k";
  } else {
    par.numbers = absl::StrJoin(per_m, "; ");
    par.verdict = m_parallel_most == m_values ? Verdict::kMatched
                  : m_parallel_any > 0        ? Verdict::kPartly
                                              : Verdict::kNotMatched;
    intr.numbers = absl::StrFormat(
        "%d of %d completed missions with m > k have an interrupted object; "
        "longest pause %.1f s",
        interrupted_missions, missions_total, longest);
    intr.verdict =
        interrupted_missions > 0 ? Verdict::kMatched : Verdict::kNotMatched;
  }
  return {seq, par, intr};
}

// Claim 6: exploration time per drone does not fall as m grows.
ClaimResult ExplorationFlat(const StudyData& data, const ReportOptions& o) {
  ClaimResult r = MakeClaim(
      "6", "Exploration time per drone does not fall as m grows.",
      absl::StrCat(
          "Scenario A, AD, k = ", o.fig7_k,
          ": least-squares slope of each completed mission's mean exploration "
          "time per drone against m; the claim fails when the slope is below "
          "zero by more than two standard errors."));
  std::vector<std::pair<double, double>> points;  // (m, explore s)
  std::vector<std::string> per_m;
  for (const auto& [m, records] : data.fig7) {
    double sum = 0;
    int n = 0;
    for (const auto& rec : records) {
      if (!rec.completed) continue;
      const double e = MeanExploreSPerDrone(rec);
      points.emplace_back(m, e);
      sum += e;
      ++n;
    }
    if (n > 0) per_m.push_back(absl::StrFormat("m=%d %.1f s", m, sum / n));
  }
  std::set<double> distinct;
  for (const auto& p : points) distinct.insert(p.first);
  if (distinct.size() < 2 || points.size() < 3) {
    r.numbers =
        "fewer than two m values (or three missions) with completed "
        "missions";
    return r;
  }
  double mx = 0, my = 0;
  for (const auto& [x, y] : points) mx += x, my += y;
  mx /= points.size();
  my /= points.size();
  double sxx = 0, sxy = 0;
  for (const auto& [x, y] : points) {
    sxx += (x - mx) * (x - mx);
    sxy += (x - mx) * (y - my);
  }
  const double slope = sxy / sxx;
  double sse = 0;
  for (const auto& [x, y] : points) {
    const double e = y - (my + slope * (x - mx));
    sse += e * e;
  }
  const double se =
      points.size() > 2 ? std::sqrt(sse / (points.size() - 2) / sxx) : 0;
  r.numbers = absl::StrFormat(
      "mean exploration per drone %s; slope %.2f ± %.2f s per drone (one "
      "standard error, %d missions)",
      absl::StrJoin(per_m, ", "), slope, se, static_cast<int>(points.size()));
  r.verdict = slope >= -2 * se ? Verdict::kMatched : Verdict::kNotMatched;
  return r;
}

}  // namespace

double TickSeconds(const storage::MissionRecord& record) {
  const nlohmann::json config =
      nlohmann::json::parse(record.config_json, nullptr, false);
  if (config.is_object() && config.contains("tick_s") &&
      config["tick_s"].is_number() && config["tick_s"].get<double>() > 0) {
    return config["tick_s"].get<double>();
  }
  return 0.05;
}

CoverageShape AnalyseCoverage(const storage::MissionRecord& record) {
  const double tick_s = TickSeconds(record);
  std::map<std::string, std::vector<double>> times;
  for (const storage::Capture& c : record.captures) {
    if (c.valid) times[c.object_id].push_back(c.tick * tick_s);
  }
  CoverageShape shape;
  std::vector<std::pair<double, int>> events;  // (time, +1 start / -1 end)
  for (auto& [object, t] : times) {
    std::sort(t.begin(), t.end());
    ++shape.objects_captured;
    double pause = 0;
    for (size_t i = 1; i < t.size(); ++i)
      pause = std::max(pause, t[i] - t[i - 1]);
    if (pause > kInterruptionGapS) ++shape.interrupted;
    shape.longest_pause_s = std::max(shape.longest_pause_s, pause);
    if (t.back() > t.front()) {
      events.emplace_back(t.front(), +1);
      events.emplace_back(t.back(), -1);
    }
  }
  // Ends sort before starts at the same instant: touching spans are not
  // parallel.
  std::sort(events.begin(), events.end());
  shape.max_parallel = shape.objects_captured > 0 ? 1 : 0;
  int now = 0;
  for (const auto& [t, delta] : events) {
    now += delta;
    shape.max_parallel = std::max(shape.max_parallel, now);
  }
  return shape;
}

double MeanExploreSPerDrone(const storage::MissionRecord& record) {
  if (record.drone_stats.empty()) return 0;
  double sum = 0;
  for (const storage::DroneStats& d : record.drone_stats) sum += d.explore_s;
  return sum / record.drone_stats.size();
}

const storage::MissionRecord* RepresentativeMission(
    const std::vector<storage::MissionRecord>& records) {
  std::vector<const storage::MissionRecord*> done;
  for (const auto& r : records) {
    if (r.completed) done.push_back(&r);
  }
  if (done.empty()) return nullptr;
  std::sort(done.begin(), done.end(), [](const auto* a, const auto* b) {
    return std::tie(a->mission_time_s, a->run_index) <
           std::tie(b->mission_time_s, b->run_index);
  });
  return done[(done.size() - 1) / 2];
}

std::string VerdictName(Verdict verdict) {
  switch (verdict) {
    case Verdict::kMatched:
      return "matched";
    case Verdict::kPartly:
      return "partly matched";
    case Verdict::kNotMatched:
      return "not matched";
    case Verdict::kNotEnoughData:
      return "not enough data";
  }
  return "?";
}

std::vector<ClaimResult> EvaluateClaims(const StudyData& data,
                                        const ReportOptions& o) {
  std::vector<ClaimResult> out;
  out.push_back(GrowsWithK(data, o));
  out.push_back(SbVersusOb(data, o, true));
  out.push_back(SbVersusOb(data, o, false));
  out.push_back(AdShortest(data, o));
  out.push_back(AdDelta(data));
  for (int k = 1; k <= 3; ++k) out.push_back(FpVersusOb(data, o, k));
  for (ClaimResult& r : Timelines(data, o)) out.push_back(std::move(r));
  out.push_back(ExplorationFlat(data, o));
  return out;
}

}  // namespace simcov::study
