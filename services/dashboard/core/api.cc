#include "services/dashboard/core/api.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <set>
#include <string_view>
#include <utility>

#include "absl/strings/str_cat.h"
#include "storage/mission_json.h"

namespace simcov::dashboard {
namespace {

using nlohmann::json;

constexpr double kDefaultTickS = 0.05;  // the world's default tick, seconds

const char* CodeName(absl::StatusCode code) {
  switch (code) {
    case absl::StatusCode::kInvalidArgument:
      return "INVALID_ARGUMENT";
    case absl::StatusCode::kNotFound:
      return "NOT_FOUND";
    case absl::StatusCode::kUnavailable:
      return "UNAVAILABLE";
    case absl::StatusCode::kDataLoss:
      return "DATA_LOSS";
    case absl::StatusCode::kFailedPrecondition:
      return "FAILED_PRECONDITION";
    default:
      return "INTERNAL";
  }
}

ApiResponse Error(const absl::Status& status) {
  return {HttpStatusFor(status), json{{"error", std::string(status.message())},
                                      {"code", CodeName(status.code())}}};
}

ApiResponse BadParameter(const ParamError& e) {
  return {400, json{{"error", e.message},
                    {"code", "INVALID_ARGUMENT"},
                    {"parameter", e.parameter}}};
}

ApiResponse NotFound(const std::string& message) {
  return {404, json{{"error", message}, {"code", "NOT_FOUND"}}};
}

// Whole-string integer in [lo, hi]; from_chars takes no sign '+', no spaces.
template <class T>
std::optional<T> ParseInteger(std::string_view text, T lo, T hi) {
  T value{};
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  if (value < lo || value > hi) return std::nullopt;
  return value;
}

// Rejects unknown and repeated parameters.
bool CheckNames(const QueryParams& params,
                const std::set<std::string_view>& known, ParamError* error) {
  for (auto it = params.begin(); it != params.end(); ++it) {
    if (!known.count(it->first)) {
      std::string list;
      for (std::string_view k : known) {
        absl::StrAppend(&list, list.empty() ? "" : ", ", std::string(k));
      }
      *error = {
          it->first,
          absl::StrCat("unknown parameter '", it->first, "'",
                       known.empty() ? std::string(" (this path takes none)")
                                     : absl::StrCat(" (known: ", list, ")"))};
      return false;
    }
    if (params.count(it->first) > 1) {
      *error = {it->first,
                absl::StrCat("parameter '", it->first, "' given ",
                             params.count(it->first), " times; give it once")};
      return false;
    }
  }
  return true;
}

const std::string* Param(const QueryParams& params, const std::string& name) {
  auto it = params.find(name);
  if (it == params.end() || it->second.empty()) return nullptr;
  return &it->second;
}

json StatJson(const storage::Stat& s) {
  return {{"n", s.n}, {"mean", s.mean}, {"stddev", s.stddev}};
}

}  // namespace

int HttpStatusFor(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kOk:
      return 200;
    case absl::StatusCode::kInvalidArgument:
      return 400;
    case absl::StatusCode::kNotFound:
      return 404;
    case absl::StatusCode::kUnavailable:
    case absl::StatusCode::kFailedPrecondition:  // schema missing or newer
      return 503;
    default:
      return 500;
  }
}

absl::StatusOr<storage::MissionFilter> ParseMissionFilter(
    const QueryParams& params, ParamError* error) {
  auto fail = [&](std::string name, std::string message) {
    *error = {std::move(name), std::move(message)};
    return absl::InvalidArgumentError(error->message);
  };
  if (!CheckNames(params,
                  {"scenario", "variant", "k", "drones", "study", "since",
                   "limit", "offset", "before", "after"},
                  error)) {
    return absl::InvalidArgumentError(error->message);
  }
  storage::MissionFilter filter;
  if (const std::string* v = Param(params, "scenario")) filter.scenario = *v;
  if (const std::string* v = Param(params, "study")) filter.study = *v;
  if (const std::string* v = Param(params, "variant")) {
    absl::StatusOr<storage::Variant> variant = storage::ParseVariant(*v);
    if (!variant.ok()) {
      return fail("variant",
                  absl::StrCat("parameter 'variant' must be one of AD, OB, SB, "
                               "FP, got '",
                               *v, "'"));
    }
    filter.variant = *variant;
  }
  struct IntParam {
    const char* name;
    int lo, hi;
  };
  for (const IntParam& p :
       {IntParam{"k", 1, 1000000}, IntParam{"drones", 1, 1000000},
        IntParam{"limit", 1, kMaxPageLimit},
        IntParam{"offset", 0, 2000000000}}) {
    const std::string* v = Param(params, p.name);
    if (v == nullptr) continue;
    std::optional<int> value = ParseInteger<int>(*v, p.lo, p.hi);
    if (!value) {
      return fail(p.name, absl::StrCat("parameter '", p.name,
                                       "' must be an integer in [", p.lo, ", ",
                                       p.hi, "], got '", *v, "'"));
    }
    const std::string_view name = p.name;
    if (name == "k") filter.k = *value;
    if (name == "drones") filter.drones = *value;
    if (name == "limit") filter.limit = *value;
    if (name == "offset") filter.offset = *value;
  }
  // Keyset cursors: mission ids (the next_before / prev_after of a page).
  for (const char* name : {"before", "after"}) {
    const std::string* v = Param(params, name);
    if (v == nullptr) continue;
    const int64_t lo = std::string_view(name) == "before" ? 1 : 0;
    std::optional<int64_t> id = ParseInteger<int64_t>(*v, lo, INT64_MAX);
    if (!id) {
      return fail(name, absl::StrCat("parameter '", name,
                                     "' must be a mission id, an integer in [",
                                     lo, ", ", INT64_MAX, "], got '", *v, "'"));
    }
    (std::string_view(name) == "before" ? filter.before_id : filter.after_id) =
        *id;
  }
  if (filter.before_id && filter.after_id) {
    return fail("after",
                "parameters 'before' and 'after' cannot be combined; give one");
  }
  if ((filter.before_id || filter.after_id) && filter.offset != 0) {
    return fail("offset",
                absl::StrCat("parameter 'offset' cannot be combined with '",
                             filter.before_id ? "before" : "after",
                             "' (a cursor already says where the page is)"));
  }
  if (const std::string* v = Param(params, "since")) {
    // A date (midnight UTC) or an RFC 3339 time.
    const bool date_only = v->size() == 10 && (*v)[4] == '-' && (*v)[7] == '-';
    absl::StatusOr<storage::Timestamp> t =
        storage::ParseTimestamp(date_only ? *v + "T00:00:00Z" : *v);
    if (!t.ok()) {
      return fail("since",
                  absl::StrCat("parameter 'since' must be a date "
                               "(2026-12-01) or an RFC 3339 time, got '",
                               *v, "'"));
    }
    filter.since = *t;
  }
  if (absl::Status s = filter.Validate(); !s.ok()) {
    return fail("filter", std::string(s.message()));
  }
  return filter;
}

json StudyInfoJson(const storage::StudyInfo& s) {
  return {{"name", s.name},
          {"created_at", storage::FormatTimestamp(s.created_at)},
          {"missions", s.missions},
          {"completed", s.completed}};
}

json StudySummaryJson(const storage::StudySummary& s) {
  json cells = json::array();
  for (const storage::StudyCell& c : s.cells) {
    cells.push_back(
        {{"scenario", c.scenario},
         {"variant", std::string(storage::VariantName(c.variant))},
         {"k", c.k},
         {"drones", c.drones},
         {"runs", c.runs},
         {"completed", c.completed},
         {"time_limit", c.time_limit},
         {"incomplete_coverage", c.incomplete_coverage},
         {"failed", c.failed},
         {"interrupted", c.interrupted},
         {"mission_time_s", StatJson(c.mission_time_s)},
         {"mean_delta_px_per_m", StatJson(c.mean_delta_px_per_m)},
         {"missions_with_collision", c.with_collision},
         {"collisions", c.collisions},
         {"collision_s", c.collision_s},
         {"separation_violations", c.separation_violations},
         {"object_distance_violations", c.object_distance_violations}});
  }
  json by_variant = json::array();
  for (const storage::VariantDelta& v : s.delta_by_variant) {
    by_variant.push_back(
        {{"variant", std::string(storage::VariantName(v.variant))},
         {"mean_delta_px_per_m", StatJson(v.mean_delta_px_per_m)}});
  }
  return {{"name", s.name},
          {"cells", std::move(cells)},
          {"delta_by_variant", std::move(by_variant)}};
}

std::optional<storage::TrajectorySample> InterpolatePosition(
    const std::vector<storage::TrajectorySample>& samples, int drone_id,
    double t_s) {
  const storage::TrajectorySample* before = nullptr;
  const storage::TrajectorySample* after = nullptr;
  for (const storage::TrajectorySample& s : samples) {
    if (s.drone_id != drone_id) continue;
    if (s.t_s <= t_s && (before == nullptr || s.t_s >= before->t_s))
      before = &s;
    if (s.t_s >= t_s && (after == nullptr || s.t_s < after->t_s)) after = &s;
  }
  if (before == nullptr && after == nullptr) return std::nullopt;
  if (before == nullptr) return *after;
  if (after == nullptr || after->t_s == before->t_s) return *before;
  const double w = (t_s - before->t_s) / (after->t_s - before->t_s);
  storage::TrajectorySample p = *before;
  p.t_s = t_s;
  p.x_m = before->x_m + w * (after->x_m - before->x_m);
  p.y_m = before->y_m + w * (after->y_m - before->y_m);
  p.z_m = before->z_m + w * (after->z_m - before->z_m);
  // Yaw along the shorter arc.
  const double dyaw =
      std::remainder(after->yaw_rad - before->yaw_rad, 2 * M_PI);
  p.yaw_rad = std::remainder(before->yaw_rad + w * dyaw, 2 * M_PI);
  return p;
}

json MissionDetailJson(const storage::MissionRecord& record) {
  json j = storage::ToJson(record, storage::JsonDetail::kFull);
  const json& config = j["config"];
  double tick_s = kDefaultTickS;
  if (config.is_object()) {
    auto it = config.find("tick_s");
    if (it != config.end() && it->is_number() && it->get<double>() > 0) {
      tick_s = it->get<double>();
    }
    auto scene = config.find("scene");
    j["scene"] =
        scene != config.end() && scene->is_object() ? *scene : json(nullptr);
  } else {
    j["scene"] = nullptr;
  }
  j["tick_s"] = tick_s;
  json& captures = j["captures"];
  for (size_t i = 0; i < record.captures.size() && i < captures.size(); ++i) {
    const storage::Capture& c = record.captures[i];
    json positions = json::array();
    for (int drone : c.drone_ids) {
      std::optional<storage::TrajectorySample> p = InterpolatePosition(
          record.trajectories, drone, static_cast<double>(c.tick) * tick_s);
      if (!p) continue;
      positions.push_back({{"drone_id", drone},
                           {"x_m", p->x_m},
                           {"y_m", p->y_m},
                           {"z_m", p->z_m},
                           {"yaw_rad", p->yaw_rad}});
    }
    captures[i]["positions_at_capture"] = std::move(positions);
  }
  return j;
}

ApiResponse Api::Get(const std::string& path, const QueryParams& params) {
  if (path == "/healthz") return Health();
  if (path == "/api/missions") return ListMissions(params);
  const std::string kMission = "/api/missions/";
  if (path.rfind(kMission, 0) == 0) {
    return GetMission(path.substr(kMission.size()), params);
  }
  if (path == "/api/studies") return ListStudies(params);
  const std::string kStudy = "/api/studies/";
  const std::string kSummary = "/summary";
  if (path.size() > kStudy.size() + kSummary.size() &&
      path.rfind(kStudy, 0) == 0 &&
      path.compare(path.size() - kSummary.size(), kSummary.size(), kSummary) ==
          0) {
    return StudySummary(path.substr(kStudy.size(), path.size() - kStudy.size() -
                                                       kSummary.size()),
                        params);
  }
  return NotFound(absl::StrCat("no API path ", path));
}

ApiResponse Api::ListMissions(const QueryParams& params) {
  ParamError bad;
  absl::StatusOr<storage::MissionFilter> filter =
      ParseMissionFilter(params, &bad);
  if (!filter.ok()) return BadParameter(bad);
  absl::StatusOr<storage::MissionPage> page = pool_.Run<storage::MissionPage>(
      [&](storage::Store& store) { return store.ListMissions(*filter); });
  if (!page.ok()) return Error(page.status());
  json missions = json::array();
  for (const storage::MissionSummary& m : page->missions) {
    missions.push_back(storage::ToJson(m));
  }
  const int64_t shown = static_cast<int64_t>(page->missions.size());
  // Cursors of the neighbouring pages: before=next_before is the older page,
  // after=prev_after the newer one; null when there is none.
  json next_before = nullptr;
  json prev_after = nullptr;
  if (shown > 0 && page->newer + shown < page->total) {
    next_before = page->missions.back().id;
  }
  if (page->newer > 0) {
    if (shown > 0) {
      prev_after = page->missions.front().id;
    } else if (filter->before_id) {
      prev_after = *filter->before_id - 1;  // every mission from `before` on
    }
  }
  return {200, json{{"total", page->total},
                    {"offset", page->newer},
                    {"limit", filter->limit},
                    {"next_before", std::move(next_before)},
                    {"prev_after", std::move(prev_after)},
                    {"missions", std::move(missions)}}};
}

ApiResponse Api::GetMission(const std::string& id_text,
                            const QueryParams& params) {
  ParamError bad;
  if (!CheckNames(params, {}, &bad)) return BadParameter(bad);
  std::optional<int64_t> id = ParseInteger<int64_t>(id_text, 1, INT64_MAX);
  if (!id) {
    return BadParameter(
        {"id", absl::StrCat("mission id must be a positive integer, got '",
                            id_text, "'")});
  }
  absl::StatusOr<storage::MissionRecord> record =
      pool_.Run<storage::MissionRecord>(
          [&](storage::Store& store) { return store.GetMission(*id); });
  if (!record.ok()) {
    if (absl::IsNotFound(record.status())) {
      return NotFound(absl::StrCat("no mission ", *id));
    }
    return Error(record.status());
  }
  return {200, MissionDetailJson(*record)};
}

ApiResponse Api::ListStudies(const QueryParams& params) {
  ParamError bad;
  if (!CheckNames(params, {}, &bad)) return BadParameter(bad);
  absl::StatusOr<std::vector<storage::StudyInfo>> studies =
      pool_.Run<std::vector<storage::StudyInfo>>(
          [](storage::Store& store) { return store.ListStudies(); });
  if (!studies.ok()) return Error(studies.status());
  json list = json::array();
  for (const storage::StudyInfo& s : *studies) list.push_back(StudyInfoJson(s));
  return {200, json{{"studies", std::move(list)}}};
}

ApiResponse Api::StudySummary(const std::string& name,
                              const QueryParams& params) {
  ParamError bad;
  if (!CheckNames(params, {}, &bad)) return BadParameter(bad);
  absl::StatusOr<storage::StudySummary> summary =
      pool_.Run<storage::StudySummary>(
          [&](storage::Store& store) { return store.SummariseStudy(name); });
  if (!summary.ok()) {
    if (absl::IsNotFound(summary.status())) {
      return NotFound(absl::StrCat("no study '", name, "'"));
    }
    return Error(summary.status());
  }
  return {200, StudySummaryJson(*summary)};
}

ApiResponse Api::Health() {
  // Liveness of the dashboard itself: 200 while it serves, with the
  // database's state alongside (a database outage is reported, not fatal).
  absl::StatusOr<bool> reachable =
      pool_.Run<bool>([](storage::Store& store) -> absl::StatusOr<bool> {
        absl::StatusOr<std::vector<storage::StudyInfo>> s = store.ListStudies();
        if (!s.ok()) return s.status();
        return true;
      });
  json body{{"status", "ok"}, {"database", reachable.ok() ? "up" : "down"}};
  if (!reachable.ok())
    body["database_error"] = std::string(reachable.status().message());
  return {200, std::move(body)};
}

}  // namespace simcov::dashboard
