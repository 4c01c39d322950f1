#include "cli/missions_cmd.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <map>
#include <memory>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/time.h"
#include "nlohmann/json.hpp"
#include "storage/mission_json.h"
#include "storage/open_store.h"
#include "storage/store.h"

namespace simcov::cli {
namespace {

using storage::MissionRecord;
using storage::MissionSummary;

// A plain text table: columns padded to their widest cell (counted in
// characters, so "δ" takes one column), numbers right-aligned.
class Table {
 public:
  explicit Table(std::vector<std::string> header,
                 std::vector<bool> right_aligned)
      : right_(std::move(right_aligned)) {
    rows_.push_back(std::move(header));
  }
  void Add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }

  std::string Render(const std::string& indent = "") const {
    std::vector<size_t> width(rows_[0].size(), 0);
    for (const auto& row : rows_) {
      for (size_t c = 0; c < row.size(); ++c) {
        width[c] = std::max(width[c], Chars(row[c]));
      }
    }
    std::string out;
    for (const auto& row : rows_) {
      std::string line = indent;
      for (size_t c = 0; c < row.size(); ++c) {
        const std::string pad(width[c] - Chars(row[c]), ' ');
        const bool last = c + 1 == row.size();
        if (right_[c]) {
          absl::StrAppend(&line, pad, row[c]);
        } else {
          absl::StrAppend(&line, row[c], last ? "" : pad);
        }
        if (!last) line += "  ";
      }
      absl::StrAppend(&out, line, "\n");
    }
    return out;
  }

 private:
  static size_t Chars(const std::string& s) {
    return static_cast<size_t>(std::count_if(
        s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; }));
  }
  std::vector<bool> right_;
  std::vector<std::vector<std::string>> rows_;
};

std::string Fixed(double v, int digits = 1) {
  return absl::StrFormat("%.*f", digits, v);
}
std::string Fixed(const std::optional<double>& v, int digits = 1) {
  return v.has_value() ? Fixed(*v, digits) : "-";
}
std::string Percent(double fraction) {
  return absl::StrFormat("%.1f %%", 100 * fraction);
}
std::string ShortTime(storage::Timestamp t) {
  return absl::FormatTime("%Y-%m-%d %H:%M:%S",
                          absl::FromUnixMicros(t.time_since_epoch().count()),
                          absl::UTCTimeZone());
}
std::string StudyCell(const std::optional<std::string>& study,
                      const std::optional<int>& run) {
  if (!study.has_value()) return "-";
  return run.has_value() ? absl::StrCat(*study, " #", *run) : *study;
}

struct ListFlags {
  std::string db, scenario, variant, study, since;
  int k = 0, drones = 0, limit = 50, offset = 0;
  bool json = false;
  CLI::Option *scenario_opt, *variant_opt, *k_opt, *drones_opt, *study_opt,
      *since_opt;
};

int Error(const char* command, const std::string& message, int code = 1) {
  std::fprintf(stderr, "simcov missions %s: %s\n", command, message.c_str());
  return code;
}

// "1 collision", "3 collisions".
std::string Count(int64_t n, const char* singular, const char* plural) {
  return absl::StrCat(n, " ", n == 1 ? singular : plural);
}

int List(const ListFlags& f) {
  storage::MissionFilter filter;
  if (f.scenario_opt->count()) filter.scenario = f.scenario;
  if (f.variant_opt->count()) {
    absl::StatusOr<storage::Variant> v = storage::ParseVariant(f.variant);
    if (!v.ok())
      return Error("list", absl::StrCat("--variant: ", v.status().message()),
                   2);
    filter.variant = *v;
  }
  if (f.k_opt->count()) filter.k = f.k;
  if (f.drones_opt->count()) filter.drones = f.drones;
  if (f.study_opt->count()) filter.study = f.study;
  if (f.since_opt->count()) {
    const auto now = std::chrono::time_point_cast<std::chrono::microseconds>(
        std::chrono::system_clock::now());
    absl::StatusOr<storage::Timestamp> since = ParseSince(f.since, now);
    if (!since.ok())
      return Error("list", std::string(since.status().message()), 2);
    filter.since = *since;
  }
  filter.limit = f.limit;
  filter.offset = f.offset;
  if (absl::Status s = filter.Validate(); !s.ok()) {
    return Error("list", absl::StrCat("--", s.message()), 2);
  }
  absl::StatusOr<std::unique_ptr<storage::Store>> store =
      storage::OpenStore(f.db);
  if (!store.ok()) return Error("list", std::string(store.status().message()));
  absl::StatusOr<storage::MissionPage> page = (*store)->ListMissions(filter);
  if (!page.ok()) return Error("list", std::string(page.status().message()));

  if (f.json) {
    std::printf("%s\n", MissionListJson(*page, filter.offset).dump().c_str());
  } else {
    std::printf("%s", FormatMissionList(*page, filter.offset).c_str());
  }
  return 0;
}

// Role timeline of one drone, wrapped to about 100 columns.
std::string Timeline(const MissionRecord& r, int drone) {
  std::vector<std::string> parts;
  for (const storage::RoleInterval& i : r.role_intervals) {
    if (i.drone_id != drone) continue;
    parts.push_back(absl::StrFormat("%s %.1f-%.1f",
                                    std::string(storage::RoleName(i.role)),
                                    i.start_s, i.end_s));
  }
  std::string out, line = absl::StrFormat("  %3d  ", drone);
  const std::string continuation(7, ' ');
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string piece = parts[i] + (i + 1 < parts.size() ? "," : "");
    if (line.size() + piece.size() > 100 && line.size() > continuation.size()) {
      absl::StrAppend(&out, line, "\n");
      line = continuation;
    } else if (line.size() > continuation.size()) {
      line += " ";
    }
    line += piece;
  }
  absl::StrAppend(&out, line, "\n");
  return out;
}

}  // namespace

nlohmann::json MissionListJson(const storage::MissionPage& page, int offset) {
  nlohmann::json missions = nlohmann::json::array();
  for (const MissionSummary& m : page.missions) {
    missions.push_back(storage::ToJson(m));
  }
  return {{"total", page.total},
          {"offset", offset},
          {"missions", std::move(missions)}};
}

std::string FormatMissionList(const storage::MissionPage& page, int offset) {
  if (page.missions.empty()) {
    return page.total == 0
               ? "no missions match\n"
               : absl::StrFormat("no missions on this page (%d match)\n",
                                 page.total);
  }
  Table table({"ID", "STARTED (UTC)", "SCENARIO", "VAR", "K", "M", "SEED",
               "STATUS", "TIME s", "COVERAGE", "δ px/m", "COLL", "COLL s",
               "SEP", "OBJ", "WALL s", "STUDY"},
              {true, false, false, false, true, true, true, false, true, true,
               true, true, true, true, true, true, false});
  for (const MissionSummary& m : page.missions) {
    table.Add({absl::StrCat(m.id), ShortTime(m.started_at), m.scenario,
               std::string(storage::VariantName(m.variant)), absl::StrCat(m.k),
               absl::StrCat(m.drones), absl::StrCat(m.seed),
               std::string(storage::MissionStatusName(m.status)),
               Fixed(m.mission_time_s), Percent(m.coverage_fraction),
               Fixed(m.mean_delta_px_per_m), absl::StrCat(m.collisions),
               Fixed(m.collision_s), absl::StrCat(m.separation_violations),
               absl::StrCat(m.object_distance_violations), Fixed(m.wall_time_s),
               StudyCell(m.study, m.run_index)});
  }
  return absl::StrCat(
      table.Render(),
      absl::StrFormat("%d of %d matching mission%s (from #%d, newest first)\n",
                      page.missions.size(), page.total,
                      page.total == 1 ? "" : "s", offset + 1),
      "δ: achieved on the true surfaces; COLL: collisions (contacts), COLL s: "
      "time in contact; SEP: drone pairs closer than 3 m; OBJ: drones closer "
      "than 3 m to a building or obstacle (episodes)\n");
}

std::string FormatMission(const MissionRecord& r) {
  std::string out = absl::StrFormat("mission %d  (uid %s)\n", r.id, r.uid);
  auto field = [&out](const std::string& name, const std::string& value) {
    const size_t chars = static_cast<size_t>(std::count_if(
        name.begin(), name.end(), [](char c) { return (c & 0xC0) != 0x80; }));
    absl::StrAppend(&out, "  ", name, std::string(14 - chars, ' '), value,
                    "\n");
  };
  field("scenario", absl::StrCat(r.scenario, "  (hash ", r.scenario_hash, ")"));
  field("parameters", absl::StrCat(storage::VariantName(r.variant), "  k = ",
                                   r.k, "  m = ", r.drones, "  seed ", r.seed));
  field("study", StudyCell(r.study, r.run_index));
  std::string status(storage::MissionStatusName(r.status));
  if (r.status == storage::MissionStatus::kIncompleteCoverage) {
    status +=
        " (the agents reported done; the truth says not everything is "
        "covered)";
  }
  field("status", status);
  field("mission time", Fixed(r.mission_time_s) + " s (simulated)");
  field("agents done", r.agents_done_at_s
                           ? Fixed(*r.agents_done_at_s) + " s (simulated)"
                           : std::string("- (the mission ended otherwise)"));
  field("coverage", Percent(r.coverage_fraction));
  field("mean δ", r.mean_delta_px_per_m
                      ? Fixed(*r.mean_delta_px_per_m) +
                            " px/m (achieved on the true surfaces)"
                      : std::string("- (nothing covered)"));
  field("planned δ",
        r.planned_delta_px_per_m
            ? Fixed(*r.planned_delta_px_per_m) +
                  " px/m (mean over the captured groups)"
            : std::string("- (nothing captured, or not recorded)"));
  field("messages",
        absl::StrCat("sent ", r.messages.sent, ", delivered ",
                     r.messages.delivered, ", dropped ", r.messages.dropped));
  field("safety",
        absl::StrCat(
            Count(r.collisions, "collision", "collisions"), " (",
            Fixed(r.collision_s), " s in contact), ",
            Count(r.separation_violations, "separation violation",
                  "separation violations"),
            " (drones < 3 m apart), ",
            Count(r.object_distance_violations, "object-distance violation",
                  "object-distance violations"),
            " (drone < 3 m from a building or obstacle)"));
  field("started", storage::FormatTimestamp(r.started_at));
  field("wall time", absl::StrCat(Fixed(r.wall_time_s, 2), " s, ",
                                  Fixed(r.sim_speed_factor), "x real time"));
  field("software", r.software_version);

  if (!r.objects.empty()) {
    Table objects(
        {"OBJECT", "DETECTED s", "READY s", "COVERED s", "COVERAGE TIME s"},
        {true, true, true, true, true});
    for (const storage::ObjectTimes& o : r.objects) {
      std::optional<double> span;
      if (o.ready_at_s && o.covered_at_s)
        span = *o.covered_at_s - *o.ready_at_s;
      objects.Add({absl::StrCat(o.id), Fixed(o.detected_at_s),
                   Fixed(o.ready_at_s), Fixed(o.covered_at_s), Fixed(span)});
    }
    absl::StrAppend(&out, "\nobjects (coverage time: ready to covered)\n",
                    objects.Render("  "));
  }
  if (!r.drone_stats.empty()) {
    Table drones({"DRONE", "EXPLORE s", "OBSERVE s", "AUCTION s", "COVER s",
                  "DISTANCE m"},
                 {true, true, true, true, true, true});
    for (const storage::DroneStats& d : r.drone_stats) {
      drones.Add({absl::StrCat(d.id), Fixed(d.explore_s), Fixed(d.observe_s),
                  Fixed(d.auction_s), Fixed(d.cover_s), Fixed(d.distance_m)});
    }
    absl::StrAppend(&out, "\ndrones (time per role)\n", drones.Render("  "));
  }
  if (!r.messages_by_type.empty()) {
    Table messages({"TYPE", "SENT", "DELIVERED", "DROPPED"},
                   {false, true, true, true});
    for (const auto& [type, c] : r.messages_by_type) {
      messages.Add({type, absl::StrCat(c.sent), absl::StrCat(c.delivered),
                    absl::StrCat(c.dropped)});
    }
    absl::StrAppend(&out, "\nmessages by type\n", messages.Render("  "));
  }
  if (!r.role_intervals.empty()) {
    absl::StrAppend(&out, "\nrole timeline (simulated s)\n");
    std::vector<int> ids;
    for (const storage::RoleInterval& i : r.role_intervals)
      ids.push_back(i.drone_id);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    for (int id : ids) absl::StrAppend(&out, Timeline(r, id));
  }
  const auto valid =
      std::count_if(r.captures.begin(), r.captures.end(),
                    [](const storage::Capture& c) { return c.valid; });
  absl::StrAppendFormat(&out, "\ncaptures      %d (%d valid, %d rejected)\n",
                        r.captures.size(), valid, r.captures.size() - valid);
  int shown = 0;
  for (const storage::Capture& c : r.captures) {
    if (c.valid || shown == 10) continue;
    ++shown;
    absl::StrAppendFormat(&out, "  tick %d, group %d, drones %s: %s\n", c.tick,
                          c.group_id, absl::StrJoin(c.drone_ids, ","),
                          c.reason);
  }
  if (r.trajectories.empty()) {
    absl::StrAppend(&out, "trajectories  none\n");
  } else {
    double t0 = r.trajectories[0].t_s, t1 = t0;
    std::map<int, int> per_drone;
    for (const storage::TrajectorySample& t : r.trajectories) {
      t0 = std::min(t0, t.t_s);
      t1 = std::max(t1, t.t_s);
      ++per_drone[t.drone_id];
    }
    absl::StrAppendFormat(&out,
                          "trajectories  %d samples of %d drones, %.1f-%.1f s "
                          "(--json for all of them)\n",
                          r.trajectories.size(), per_drone.size(), t0, t1);
  }
  return out;
}

namespace {

int Show(const std::string& db, int64_t id, bool json) {
  absl::StatusOr<std::unique_ptr<storage::Store>> store =
      storage::OpenStore(db);
  if (!store.ok()) return Error("show", std::string(store.status().message()));
  absl::StatusOr<MissionRecord> record = (*store)->GetMission(id);
  if (!record.ok()) {
    return Error("show", std::string(record.status().message()),
                 absl::IsNotFound(record.status()) ? 2 : 1);
  }
  if (json) {
    std::printf(
        "%s\n",
        storage::ToJson(*record, storage::JsonDetail::kFull).dump().c_str());
  } else {
    std::printf("%s", FormatMission(*record).c_str());
  }
  return 0;
}

constexpr char kDbHelp[] =
    "libpq conninfo or URL; default $SIMCOV_DB, else the embedded cluster";

}  // namespace

absl::StatusOr<storage::Timestamp> ParseSince(const std::string& text,
                                              storage::Timestamp now) {
  absl::Time t;
  std::string ignored;
  if (absl::ParseTime(absl::RFC3339_full, text, &t, &ignored) ||
      absl::ParseTime("%Y-%m-%d", text, absl::UTCTimeZone(), &t, &ignored)) {
    return storage::Timestamp(std::chrono::microseconds(absl::ToUnixMicros(t)));
  }
  int64_t amount = 0;
  const char* end = text.data() + text.size();
  auto [unit, ec] = std::from_chars(text.data(), end, amount);
  static const std::map<std::string, int64_t> kUnitSeconds = {
      {"s", 1}, {"m", 60}, {"h", 3600}, {"d", 86400}, {"w", 7 * 86400}};
  auto it = kUnitSeconds.find(std::string(unit, end));
  if (ec == std::errc() && amount >= 0 && unit != text.data() &&
      it != kUnitSeconds.end()) {
    return now - std::chrono::seconds(amount * it->second);
  }
  return absl::InvalidArgumentError(
      absl::StrCat("--since must be a date (2026-12-01), an RFC 3339 time "
                   "(2026-12-01T08:00:00Z) or an age (90m, 12h, 7d, 2w), got '",
                   text, "'"));
}

void AddMissionsCommands(CLI::App& app) {
  CLI::App* missions = app.add_subcommand("missions", "query stored missions");
  missions->require_subcommand(1);

  auto f = std::make_shared<ListFlags>();
  CLI::App* list = missions->add_subcommand(
      "list", "list stored missions, newest first, with optional filters");
  f->scenario_opt =
      list->add_option("--scenario", f->scenario, "scenario name");
  f->variant_opt =
      list->add_option("--variant", f->variant, "AD, OB, SB or FP");
  f->k_opt = list->add_option("--k", f->k, "views per constellation");
  f->drones_opt = list->add_option("--drones", f->drones, "number of drones m");
  f->study_opt = list->add_option("--study", f->study, "study name");
  f->since_opt =
      list->add_option("--since", f->since,
                       "started at or after: 2026-12-01, an RFC 3339 time, "
                       "or an age such as 12h or 7d");
  list->add_option("--limit", f->limit, "rows to show (1..10000)")
      ->capture_default_str();
  list->add_option("--offset", f->offset, "matching rows to skip")
      ->capture_default_str();
  list->add_flag("--json", f->json, "print JSON: {total, offset, missions}");
  list->add_option("--db", f->db, kDbHelp);
  list->callback([f] { throw CLI::RuntimeError(List(*f)); });

  struct ShowFlags {
    std::string db;
    int64_t id = 0;
    bool json = false;
  };
  auto s = std::make_shared<ShowFlags>();
  CLI::App* show = missions->add_subcommand(
      "show", "everything stored about one mission, with its timelines");
  show->add_option("id", s->id, "mission id (from missions list)")->required();
  show->add_flag("--json", s->json,
                 "print the full JSON (run --json plus role intervals, "
                 "captures, trajectories)");
  show->add_option("--db", s->db, kDbHelp);
  show->callback([s] { throw CLI::RuntimeError(Show(s->db, s->id, s->json)); });
}

}  // namespace simcov::cli
