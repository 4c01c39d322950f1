#include "cli/study/compare.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "storage/mission.h"

namespace simcov::study {
namespace {

using storage::MissionSummary;
using Key = std::tuple<std::string, int, int, int, uint64_t>;

Key KeyOf(const MissionSummary& m) {
  return {m.scenario, static_cast<int>(m.variant), m.k, m.drones, m.seed};
}

std::string KeyName(const MissionSummary& m) {
  return absl::StrCat(m.scenario, " ", storage::VariantName(m.variant),
                      " k=", m.k, " m=", m.drones, " seed ", m.seed);
}

absl::StatusOr<std::map<Key, const MissionSummary*>> Index(
    const std::string& name, const std::vector<MissionSummary>& missions) {
  std::map<Key, const MissionSummary*> index;
  for (const MissionSummary& m : missions) {
    auto [it, inserted] = index.emplace(KeyOf(m), &m);
    if (!inserted) {
      return absl::InvalidArgumentError(absl::StrCat(
          "study ", name, " holds missions ", it->second->id, " and ", m.id,
          " of one cell and seed (", KeyName(m), "): they cannot be paired"));
    }
  }
  return index;
}

struct Pair {
  const MissionSummary* baseline;
  const MissionSummary* study;
};

PairedFigures Figures(const std::string& label,
                      const std::vector<Pair>& pairs) {
  PairedFigures f;
  f.label = label;
  f.pairs = static_cast<int>(pairs.size());
  std::vector<double> ratios;
  for (const Pair& p : pairs) {
    f.completed_baseline += p.baseline->completed;
    f.completed_study += p.study->completed;
    f.with_collision_baseline += p.baseline->collisions > 0;
    f.with_collision_study += p.study->collisions > 0;
    f.collisions_baseline += p.baseline->collisions;
    f.collisions_study += p.study->collisions;
    f.collision_s_baseline += p.baseline->collision_s;
    f.collision_s_study += p.study->collision_s;
    f.separation_violations_baseline += p.baseline->separation_violations;
    f.separation_violations_study += p.study->separation_violations;
    f.object_distance_violations_baseline +=
        p.baseline->object_distance_violations;
    f.object_distance_violations_study += p.study->object_distance_violations;
    if (p.baseline->completed && p.study->completed &&
        p.baseline->mission_time_s > 0) {
      ratios.push_back(p.study->mission_time_s / p.baseline->mission_time_s);
    }
  }
  f.both_completed = static_cast<int>(ratios.size());
  if (!ratios.empty()) {
    std::sort(ratios.begin(), ratios.end());
    const size_t n = ratios.size();
    f.time_ratio_mean = std::accumulate(ratios.begin(), ratios.end(), 0.0) / n;
    f.time_ratio_median =
        n % 2 == 1 ? ratios[n / 2] : 0.5 * (ratios[n / 2 - 1] + ratios[n / 2]);
    f.time_ratio_min = ratios.front();
    f.time_ratio_max = ratios.back();
  }
  return f;
}

nlohmann::json FiguresJson(const PairedFigures& f) {
  nlohmann::json j = {
      {"label", f.label},
      {"pairs", f.pairs},
      {"completed",
       {{"baseline", f.completed_baseline}, {"study", f.completed_study}}},
      {"missions_with_collision",
       {{"baseline", f.with_collision_baseline},
        {"study", f.with_collision_study}}},
      {"collisions",
       {{"baseline", f.collisions_baseline}, {"study", f.collisions_study}}},
      {"collision_s",
       {{"baseline", f.collision_s_baseline}, {"study", f.collision_s_study}}},
      {"separation_violations",
       {{"baseline", f.separation_violations_baseline},
        {"study", f.separation_violations_study}}},
      {"object_distance_violations",
       {{"baseline", f.object_distance_violations_baseline},
        {"study", f.object_distance_violations_study}}},
      {"both_completed", f.both_completed}};
  if (f.both_completed > 0) {
    j["time_ratio"] = {{"mean", f.time_ratio_mean},
                       {"median", f.time_ratio_median},
                       {"min", f.time_ratio_min},
                       {"max", f.time_ratio_max}};
  } else {
    j["time_ratio"] = nullptr;
  }
  return j;
}

}  // namespace

absl::StatusOr<Comparison> Compare(const std::string& baseline_name,
                                   const std::vector<MissionSummary>& baseline,
                                   const std::string& study_name,
                                   const std::vector<MissionSummary>& study) {
  absl::StatusOr<std::map<Key, const MissionSummary*>> base =
      Index(baseline_name, baseline);
  if (!base.ok()) return base.status();
  absl::StatusOr<std::map<Key, const MissionSummary*>> next =
      Index(study_name, study);
  if (!next.ok()) return next.status();
  Comparison c;
  c.baseline = baseline_name;
  c.study = study_name;
  std::vector<Pair> all;
  // Groups in (scenario, k, variant) order.
  std::map<std::tuple<std::string, int, int>, std::vector<Pair>> groups;
  for (const auto& [key, m] : *next) {
    auto twin = base->find(key);
    if (twin == base->end()) {
      ++c.unpaired_study;
      continue;
    }
    all.push_back({twin->second, m});
    groups[{m->scenario, m->k, static_cast<int>(m->variant)}].push_back(
        {twin->second, m});
  }
  c.unpaired_baseline = static_cast<int>(base->size() - all.size());
  if (all.empty()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "no mission of study ", study_name, " has a twin in study ",
        baseline_name,
        " (same scenario, variant, k, m and seed; run it with simcov sweep "
        "--seeds-of ",
        baseline_name, ")"));
  }
  for (const auto& [key, pairs] : groups) {
    const MissionSummary& m = *pairs.front().study;
    c.groups.push_back(Figures(absl::StrCat(m.scenario, " k=", m.k, " ",
                                            storage::VariantName(m.variant)),
                               pairs));
  }
  c.all = Figures("all", all);
  return c;
}

absl::StatusOr<std::vector<MissionSummary>> LoadStudyMissions(
    storage::Store& store, const std::string& name) {
  absl::StatusOr<std::vector<storage::StudyInfo>> studies = store.ListStudies();
  if (!studies.ok()) return studies.status();
  if (std::none_of(
          studies->begin(), studies->end(),
          [&](const storage::StudyInfo& s) { return s.name == name; })) {
    return absl::NotFoundError(absl::StrCat("no study named '", name, "'"));
  }
  std::vector<MissionSummary> missions;
  storage::MissionFilter filter;
  filter.study = name;
  filter.limit = 10000;
  while (true) {
    absl::StatusOr<storage::MissionPage> page = store.ListMissions(filter);
    if (!page.ok()) return page.status();
    if (page->missions.empty()) break;
    missions.insert(missions.end(), page->missions.begin(),
                    page->missions.end());
    filter.before_id = page->missions.back().id;  // newest first: go older
  }
  std::reverse(missions.begin(), missions.end());
  return missions;
}

std::string FormatComparison(const Comparison& c) {
  std::string out = absl::StrFormat(
      "%s against %s (baseline): %d pairs; unpaired: %d of %s, %d of %s\n\n",
      c.study, c.baseline, c.all.pairs, c.unpaired_study, c.study,
      c.unpaired_baseline, c.baseline);
  out += absl::StrFormat("%-24s %5s %11s %15s %11s %13s %11s %11s %28s\n",
                         "CELL", "PAIRS", "COMPLETED", "WITH COLLISION",
                         "COLLISIONS", "CONTACT s", "SEP. VIOL.", "OBJ. VIOL.",
                         "TIME RATIO mean/median (n)");
  auto row = [&](const PairedFigures& f) {
    const std::string ratio =
        f.both_completed > 0
            ? absl::StrFormat("%.3f / %.3f (%d)", f.time_ratio_mean,
                              f.time_ratio_median, f.both_completed)
            : std::string("-");
    out += absl::StrFormat(
        "%-24s %5d %11s %15s %11s %13s %11s %11s %28s\n", f.label, f.pairs,
        absl::StrFormat("%d -> %d", f.completed_baseline, f.completed_study),
        absl::StrFormat("%d -> %d", f.with_collision_baseline,
                        f.with_collision_study),
        absl::StrFormat("%d -> %d", f.collisions_baseline, f.collisions_study),
        absl::StrFormat("%.1f -> %.1f", f.collision_s_baseline,
                        f.collision_s_study),
        absl::StrFormat("%d -> %d", f.separation_violations_baseline,
                        f.separation_violations_study),
        absl::StrFormat("%d -> %d", f.object_distance_violations_baseline,
                        f.object_distance_violations_study),
        ratio);
  };
  for (const PairedFigures& f : c.groups) row(f);
  row(c.all);
  return out;
}

std::string ComparisonJson(const Comparison& c) {
  nlohmann::json j = {{"baseline", c.baseline},
                      {"study", c.study},
                      {"unpaired_baseline", c.unpaired_baseline},
                      {"unpaired_study", c.unpaired_study},
                      {"all", FiguresJson(c.all)},
                      {"groups", nlohmann::json::array()}};
  for (const PairedFigures& f : c.groups) j["groups"].push_back(FiguresJson(f));
  return j.dump(2);
}

}  // namespace simcov::study
