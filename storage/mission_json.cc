#include "storage/mission_json.h"

#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/time/time.h"

namespace simcov::storage {
namespace {

using nlohmann::json;

json OptionalToJson(const std::optional<double>& v) {
  return v.has_value() ? json(*v) : json(nullptr);
}

json CountsToJson(const MessageCounts& c) {
  return json{
      {"sent", c.sent}, {"delivered", c.delivered}, {"dropped", c.dropped}};
}

// The keys a mission record and a mission list row share beyond identity
// and parameters: both resolutions, when the agents were done, and the
// safety figures. T is MissionRecord or MissionSummary.
template <class T>
void PutOutcome(const T& m, json& j) {
  j["mean_delta_px_per_m"] = OptionalToJson(m.mean_delta_px_per_m);
  j["planned_delta_px_per_m"] = OptionalToJson(m.planned_delta_px_per_m);
  j["agents_done_at_s"] = OptionalToJson(m.agents_done_at_s);
  j["collisions"] = m.collisions;
  j["collision_s"] = m.collision_s;
  j["separation_violations"] = m.separation_violations;
  j["object_distance_violations"] = m.object_distance_violations;
}

std::string Show(const json& j) {
  std::string s = j.dump();
  if (s.size() > 40) s = s.substr(0, 40) + "...";
  return s;
}

// Reads typed values out of one JSON object; keeps the first error, whose
// message names the full key path ("objects[1].covered_at_s").
class Reader {
 public:
  Reader(const json& object, std::string path, absl::Status* status)
      : object_(object), path_(std::move(path)), status_(status) {
    if (!object_.is_object()) {
      Fail(path_.empty() ? "mission" : path_, "must be an object", object_);
    }
  }

  std::string Path(absl::string_view key) const {
    return path_.empty() ? std::string(key) : absl::StrCat(path_, ".", key);
  }

  // Null when absent or when the object itself is not an object.
  const json* Find(absl::string_view key) const {
    if (!object_.is_object()) return nullptr;
    auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }

  const json* Required(absl::string_view key) {
    const json* v = Find(key);
    if (v == nullptr && object_.is_object()) {
      SetError(absl::StrCat(Path(key), " is missing"));
    }
    return v;
  }

  double Double(absl::string_view key) {
    const json* v = Required(key);
    if (v == nullptr) return 0;
    if (!v->is_number()) {
      Fail(Path(key), "must be a number", *v);
      return 0;
    }
    return v->get<double>();
  }

  std::optional<double> OptionalDouble(absl::string_view key) {
    const json* v = Required(key);
    if (v == nullptr || v->is_null()) return std::nullopt;
    if (!v->is_number()) {
      Fail(Path(key), "must be a number or null", *v);
      return std::nullopt;
    }
    return v->get<double>();
  }

  int64_t Int(absl::string_view key) {
    const json* v = Required(key);
    if (v == nullptr) return 0;
    if (!v->is_number_integer() ||
        (v->is_number_unsigned() &&
         v->get<uint64_t>() >
             static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))) {
      Fail(Path(key), "must be an integer", *v);
      return 0;
    }
    return v->get<int64_t>();
  }

  int Int32(absl::string_view key) {
    const int64_t v = Int(key);
    if (v < std::numeric_limits<int>::min() ||
        v > std::numeric_limits<int>::max()) {
      Fail(Path(key), "is out of range", *Find(key));
      return 0;
    }
    return static_cast<int>(v);
  }

  uint64_t Unsigned(absl::string_view key) {
    const json* v = Required(key);
    if (v == nullptr) return 0;
    if (!v->is_number_unsigned()) {
      Fail(Path(key), "must be an unsigned integer", *v);
      return 0;
    }
    return v->get<uint64_t>();
  }

  bool Bool(absl::string_view key) {
    const json* v = Required(key);
    if (v == nullptr) return false;
    if (!v->is_boolean()) {
      Fail(Path(key), "must be true or false", *v);
      return false;
    }
    return v->get<bool>();
  }

  std::string String(absl::string_view key) {
    const json* v = Required(key);
    if (v == nullptr) return "";
    if (!v->is_string()) {
      Fail(Path(key), "must be a string", *v);
      return "";
    }
    return v->get<std::string>();
  }

  std::optional<std::string> OptionalString(absl::string_view key) {
    const json* v = Find(key);
    if (v == nullptr || v->is_null()) return std::nullopt;
    if (!v->is_string()) {
      Fail(Path(key), "must be a string or null", *v);
      return std::nullopt;
    }
    return v->get<std::string>();
  }

  // An array, or null when absent and not required.
  const json* Array(absl::string_view key, bool required) {
    const json* v = required ? Required(key) : Find(key);
    if (v == nullptr) return nullptr;
    if (!v->is_array()) {
      Fail(Path(key), "must be an array", *v);
      return nullptr;
    }
    return v;
  }

  void Fail(const std::string& path, absl::string_view what, const json& got) {
    SetError(absl::StrCat(path, " ", what, ", got ", Show(got)));
  }

  void SetError(std::string message) {
    if (status_->ok())
      *status_ = absl::InvalidArgumentError(std::move(message));
  }

 private:
  const json& object_;
  std::string path_;
  absl::Status* status_;
};

template <class T, class F>
std::vector<T> ReadList(Reader& parent, absl::string_view key, bool required,
                        absl::Status* status, F&& read_one) {
  std::vector<T> out;
  const json* array = parent.Array(key, required);
  if (array == nullptr) return out;
  out.reserve(array->size());
  for (size_t i = 0; i < array->size(); ++i) {
    Reader item((*array)[i], absl::StrCat(parent.Path(key), "[", i, "]"),
                status);
    out.push_back(read_one(item));
    if (!status->ok()) break;
  }
  return out;
}

MessageCounts ReadCounts(Reader& r) {
  MessageCounts c;
  c.sent = r.Int("sent");
  c.delivered = r.Int("delivered");
  c.dropped = r.Int("dropped");
  return c;
}

}  // namespace

std::string FormatTimestamp(Timestamp t) {
  return absl::FormatTime("%Y-%m-%dT%H:%M:%E6SZ",
                          absl::FromUnixMicros(t.time_since_epoch().count()),
                          absl::UTCTimeZone());
}

absl::StatusOr<Timestamp> ParseTimestamp(const std::string& text) {
  absl::Time t;
  std::string error;
  if (!absl::ParseTime(absl::RFC3339_full, text, &t, &error)) {
    return absl::InvalidArgumentError(
        absl::StrCat("'", text, "' is not an RFC 3339 timestamp: ", error));
  }
  return Timestamp(std::chrono::microseconds(absl::ToUnixMicros(t)));
}

json ToJson(const MissionSummary& m) {
  json j = {{"id", m.id},
            {"uid", m.uid},
            {"scenario", m.scenario},
            {"variant", std::string(VariantName(m.variant))},
            {"k", m.k},
            {"drones", m.drones},
            {"seed", m.seed},
            {"status", std::string(MissionStatusName(m.status))},
            {"completed", m.completed},
            {"mission_time_s", m.mission_time_s},
            {"coverage_fraction", m.coverage_fraction},
            {"study", m.study ? json(*m.study) : json(nullptr)},
            {"run_index", m.run_index ? json(*m.run_index) : json(nullptr)},
            {"started_at", FormatTimestamp(m.started_at)},
            {"wall_time_s", m.wall_time_s}};
  PutOutcome(m, j);
  return j;
}

json ToJson(const MissionRecord& r, JsonDetail detail) {
  json j;
  j["id"] = r.id == 0 ? json(nullptr) : json(r.id);
  j["uid"] = r.uid;
  j["scenario"] = r.scenario;
  j["scenario_hash"] = r.scenario_hash;
  j["software_version"] = r.software_version;
  j["study"] = r.study.has_value() ? json(*r.study) : json(nullptr);
  j["run_index"] = r.run_index.has_value() ? json(*r.run_index) : json(nullptr);
  j["started_at"] = FormatTimestamp(r.started_at);
  j["ended_at"] = FormatTimestamp(r.ended_at);
  j["status"] = std::string(MissionStatusName(r.status));
  j["variant"] = std::string(VariantName(r.variant));
  j["k"] = r.k;
  j["drones"] = r.drones;
  j["seed"] = r.seed;
  j["completed"] = r.completed;
  j["mission_time_s"] = r.mission_time_s;
  j["coverage_fraction"] = r.coverage_fraction;
  PutOutcome(r, j);
  json objects = json::array();
  for (const ObjectTimes& o : r.objects) {
    objects.push_back({{"id", o.id},
                       {"detected_at_s", OptionalToJson(o.detected_at_s)},
                       {"ready_at_s", OptionalToJson(o.ready_at_s)},
                       {"covered_at_s", OptionalToJson(o.covered_at_s)}});
  }
  j["objects"] = std::move(objects);
  json drones = json::array();
  for (const DroneStats& d : r.drone_stats) {
    drones.push_back({{"id", d.id},
                      {"explore_s", d.explore_s},
                      {"observe_s", d.observe_s},
                      {"auction_s", d.auction_s},
                      {"cover_s", d.cover_s},
                      {"distance_m", d.distance_m}});
  }
  j["drone_stats"] = std::move(drones);
  json messages = CountsToJson(r.messages);
  json by_type = json::object();
  for (const auto& [type, counts] : r.messages_by_type) {
    by_type[type] = CountsToJson(counts);
  }
  messages["by_type"] = std::move(by_type);
  j["messages"] = std::move(messages);
  j["wall_time_s"] = r.wall_time_s;
  j["sim_speed_factor"] = r.sim_speed_factor;
  j["config"] = json::parse(r.config_json, nullptr, /*allow_exceptions=*/false);
  if (detail == JsonDetail::kSummary) return j;

  json roles = json::array();
  for (const RoleInterval& ri : r.role_intervals) {
    roles.push_back({{"drone_id", ri.drone_id},
                     {"role", std::string(RoleName(ri.role))},
                     {"start_s", ri.start_s},
                     {"end_s", ri.end_s}});
  }
  j["role_intervals"] = std::move(roles);
  json captures = json::array();
  for (const Capture& c : r.captures) {
    json corners = json::array();
    for (const auto& p : c.partition_corners_m) corners.push_back(p);
    captures.push_back({{"group_id", c.group_id},
                        {"drone_ids", c.drone_ids},
                        {"object_id", c.object_id},
                        {"partition_corners_m", std::move(corners)},
                        {"tick", c.tick},
                        {"valid", c.valid},
                        {"reason", c.reason}});
  }
  j["captures"] = std::move(captures);
  json samples = json::array();
  for (const TrajectorySample& t : r.trajectories) {
    samples.push_back({{"drone_id", t.drone_id},
                       {"t_s", t.t_s},
                       {"x_m", t.x_m},
                       {"y_m", t.y_m},
                       {"z_m", t.z_m},
                       {"yaw_rad", t.yaw_rad}});
  }
  j["trajectories"] = std::move(samples);
  return j;
}

absl::StatusOr<MissionRecord> FromJson(const json& j) {
  absl::Status status;
  Reader r(j, "", &status);
  MissionRecord m;
  if (const json* id = r.Find("id"); id != nullptr && !id->is_null()) {
    m.id = r.Int("id");
  }
  m.uid = r.String("uid");
  m.scenario = r.String("scenario");
  m.scenario_hash = r.String("scenario_hash");
  m.software_version = r.String("software_version");
  m.study = r.OptionalString("study");
  if (const json* ri = r.Find("run_index"); ri != nullptr && !ri->is_null()) {
    m.run_index = r.Int32("run_index");
  }
  for (auto [key, field] : {std::pair{"started_at", &m.started_at},
                            std::pair{"ended_at", &m.ended_at}}) {
    const std::string text = r.String(key);
    if (!status.ok()) break;
    absl::StatusOr<Timestamp> t = ParseTimestamp(text);
    if (!t.ok()) {
      r.SetError(absl::StrCat(key, ": ", t.status().message()));
      break;
    }
    *field = *t;
  }
  if (std::string s = r.String("status"); status.ok()) {
    absl::StatusOr<MissionStatus> parsed = ParseMissionStatus(s);
    if (parsed.ok()) {
      m.status = *parsed;
    } else {
      r.SetError(absl::StrCat("status: ", parsed.status().message()));
    }
  }
  if (std::string v = r.String("variant"); status.ok()) {
    absl::StatusOr<Variant> parsed = ParseVariant(v);
    if (parsed.ok()) {
      m.variant = *parsed;
    } else {
      r.SetError(absl::StrCat("variant: ", parsed.status().message()));
    }
  }
  m.k = r.Int32("k");
  m.drones = r.Int32("drones");
  m.seed = r.Unsigned("seed");
  m.completed = r.Bool("completed");
  m.mission_time_s = r.Double("mission_time_s");
  m.coverage_fraction = r.Double("coverage_fraction");
  m.mean_delta_px_per_m = r.OptionalDouble("mean_delta_px_per_m");
  m.objects = ReadList<ObjectTimes>(r, "objects", true, &status, [](Reader& o) {
    ObjectTimes t;
    t.id = o.String("id");
    t.detected_at_s = o.OptionalDouble("detected_at_s");
    t.ready_at_s = o.OptionalDouble("ready_at_s");
    t.covered_at_s = o.OptionalDouble("covered_at_s");
    return t;
  });
  m.drone_stats =
      ReadList<DroneStats>(r, "drone_stats", true, &status, [](Reader& d) {
        DroneStats s;
        s.id = d.Int32("id");
        s.explore_s = d.Double("explore_s");
        s.observe_s = d.Double("observe_s");
        s.auction_s = d.Double("auction_s");
        s.cover_s = d.Double("cover_s");
        s.distance_m = d.Double("distance_m");
        return s;
      });
  if (const json* messages = r.Required("messages"); status.ok()) {
    Reader mr(*messages, "messages", &status);
    m.messages = ReadCounts(mr);
    if (const json* by_type = mr.Find("by_type"); by_type != nullptr) {
      if (!by_type->is_object()) {
        mr.Fail("messages.by_type", "must be an object", *by_type);
      } else {
        for (const auto& [type, counts] : by_type->items()) {
          Reader cr(counts, absl::StrCat("messages.by_type.", type), &status);
          m.messages_by_type[type] = ReadCounts(cr);
        }
      }
    }
  }
  m.collisions = r.Int("collisions");
  m.separation_violations = r.Int("separation_violations");
  // Keys added with schema version 3: optional, so that records stored or
  // spooled before them still load (with the defaults).
  if (r.Find("planned_delta_px_per_m") != nullptr) {
    m.planned_delta_px_per_m = r.OptionalDouble("planned_delta_px_per_m");
  }
  if (r.Find("agents_done_at_s") != nullptr) {
    m.agents_done_at_s = r.OptionalDouble("agents_done_at_s");
  }
  if (r.Find("collision_s") != nullptr) {
    m.collision_s = r.Double("collision_s");
  }
  if (r.Find("object_distance_violations") != nullptr) {
    m.object_distance_violations = r.Int("object_distance_violations");
  }
  m.wall_time_s = r.Double("wall_time_s");
  m.sim_speed_factor = r.Double("sim_speed_factor");
  if (const json* config = r.Find("config"); config != nullptr) {
    m.config_json = config->dump();
  }
  m.role_intervals = ReadList<RoleInterval>(
      r, "role_intervals", false, &status, [&status](Reader& ir) {
        RoleInterval ri;
        ri.drone_id = ir.Int32("drone_id");
        const std::string role = ir.String("role");
        if (status.ok()) {
          absl::StatusOr<Role> parsed = ParseRole(role);
          if (parsed.ok()) {
            ri.role = *parsed;
          } else {
            ir.SetError(
                absl::StrCat(ir.Path("role"), ": ", parsed.status().message()));
          }
        }
        ri.start_s = ir.Double("start_s");
        ri.end_s = ir.Double("end_s");
        return ri;
      });
  m.captures = ReadList<Capture>(r, "captures", false, &status, [](Reader& cr) {
    Capture c;
    c.group_id = cr.Int("group_id");
    if (const json* ids = cr.Array("drone_ids", true); ids != nullptr) {
      for (size_t i = 0; i < ids->size(); ++i) {
        const json& id = (*ids)[i];
        if (!id.is_number_integer()) {
          cr.Fail(absl::StrCat(cr.Path("drone_ids"), "[", i, "]"),
                  "must be an integer", id);
          break;
        }
        c.drone_ids.push_back(id.get<int>());
      }
    }
    c.object_id = cr.String("object_id");
    if (const json* corners = cr.Array("partition_corners_m", true);
        corners != nullptr) {
      bool ok = corners->size() == 4;
      for (size_t a = 0; ok && a < 4; ++a) {
        const json& p = (*corners)[a];
        ok = p.is_array() && p.size() == 3;
        for (size_t b = 0; ok && b < 3; ++b) {
          ok = p[b].is_number();
          if (ok) c.partition_corners_m[a][b] = p[b].get<double>();
        }
      }
      if (!ok) {
        cr.Fail(cr.Path("partition_corners_m"), "must be 4 points of 3 numbers",
                *corners);
      }
    }
    c.tick = cr.Int("tick");
    c.valid = cr.Bool("valid");
    c.reason = cr.String("reason");
    return c;
  });
  m.trajectories = ReadList<TrajectorySample>(
      r, "trajectories", false, &status, [](Reader& tr) {
        TrajectorySample t;
        t.drone_id = tr.Int32("drone_id");
        t.t_s = tr.Double("t_s");
        t.x_m = tr.Double("x_m");
        t.y_m = tr.Double("y_m");
        t.z_m = tr.Double("z_m");
        t.yaw_rad = tr.Double("yaw_rad");
        return t;
      });
  if (!status.ok()) return status;
  return m;
}

}  // namespace simcov::storage
