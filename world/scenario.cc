#include "world/scenario.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace simcov::world {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Reads a YAML document and turns every problem into "source:line: path
// message, got value".
class Reader {
 public:
  explicit Reader(std::string_view source) : source_(source) {}

  absl::Status Error(const YAML::Node& node, const std::string& path,
                     const std::string& message) const {
    return absl::InvalidArgumentError(
        absl::StrCat(source_, ":", Line(node), ": ", path, " ", message));
  }
  absl::Status ErrorAt(int line, const std::string& message) const {
    return absl::InvalidArgumentError(
        absl::StrCat(source_, ":", line, ": ", message));
  }
  static int Line(const YAML::Node& node) {
    return node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  }
  static std::string Text(const YAML::Node& node) {
    if (node.IsScalar()) return node.Scalar();
    YAML::Emitter out;
    out << YAML::Flow << node;
    return out.c_str();
  }

  absl::Status CheckKeys(const YAML::Node& map, const std::string& path,
                         const std::set<std::string>& allowed) const {
    if (!map.IsMap()) {
      return Error(map, path,
                   absl::StrCat("must be a mapping, got ", Text(map)));
    }
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) {
        return Error(kv.first,
                     path.empty() ? key : absl::StrCat(path, ".", key),
                     absl::StrCat("is not a known key (known: ",
                                  absl::StrJoin(allowed, ", "), ")"));
      }
    }
    return absl::OkStatus();
  }

  absl::StatusOr<double> Number(const YAML::Node& node,
                                const std::string& path) const {
    if (!node.IsScalar()) {
      return Error(node, path,
                   absl::StrCat("must be a number, got ", Text(node)));
    }
    double v = 0;
    if (!YAML::convert<double>::decode(node, v) || !std::isfinite(v)) {
      return Error(node, path,
                   absl::StrCat("must be a finite number, got ", Text(node)));
    }
    return v;
  }

  absl::StatusOr<double> Positive(const YAML::Node& node,
                                  const std::string& path) const {
    absl::StatusOr<double> v = Number(node, path);
    if (!v.ok()) return v;
    if (*v <= 0)
      return Error(node, path, absl::StrCat("must be > 0, got ", *v));
    return v;
  }

  absl::StatusOr<double> NonNegative(const YAML::Node& node,
                                     const std::string& path) const {
    absl::StatusOr<double> v = Number(node, path);
    if (!v.ok()) return v;
    if (*v < 0) {
      return Error(node, path, absl::StrCat("must be >= 0, got ", *v));
    }
    return v;
  }

  absl::StatusOr<geo::Vec2> Pair(const YAML::Node& node,
                                 const std::string& path) const {
    if (!node.IsSequence() || node.size() != 2) {
      return Error(node, path,
                   absl::StrCat("must be [x, y], got ", Text(node)));
    }
    absl::StatusOr<double> x = Number(node[0], absl::StrCat(path, "[0]"));
    if (!x.ok()) return x.status();
    absl::StatusOr<double> y = Number(node[1], absl::StrCat(path, "[1]"));
    if (!y.ok()) return y.status();
    return geo::Vec2(*x, *y);
  }

  absl::StatusOr<std::string> String(const YAML::Node& node,
                                     const std::string& path) const {
    if (!node.IsScalar() || node.Scalar().empty()) {
      return Error(
          node, path,
          absl::StrCat("must be a non-empty string, got ", Text(node)));
    }
    return node.Scalar();
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

#define SIMCOV_ASSIGN(lhs, expr)                        \
  do {                                                  \
    auto simcov_tmp_ = (expr);                          \
    if (!simcov_tmp_.ok()) return simcov_tmp_.status(); \
    lhs = *std::move(simcov_tmp_);                      \
  } while (0)

absl::StatusOr<ObjectSpec> ReadShape(const Reader& r, const YAML::Node& node,
                                     const std::string& path,
                                     bool id_required) {
  absl::Status keys = r.CheckKeys(
      node, path,
      {"id", "box", "footprint_m", "height_m", "sway", "appears_at_s"});
  if (!keys.ok()) return keys;
  ObjectSpec spec;
  spec.line = Reader::Line(node);
  if (node["id"]) {
    SIMCOV_ASSIGN(spec.id, r.String(node["id"], path + ".id"));
  } else if (id_required) {
    return r.Error(node, path, "needs an id");
  }
  const bool has_box = static_cast<bool>(node["box"]);
  const bool has_footprint = static_cast<bool>(node["footprint_m"]);
  if (has_box == has_footprint) {
    return r.Error(node, path, "needs exactly one of box or footprint_m");
  }
  if (has_box) {
    const YAML::Node box = node["box"];
    const std::string bpath = path + ".box";
    absl::Status bk =
        r.CheckKeys(box, bpath, {"center_m", "size_m", "height_m", "yaw_deg"});
    if (!bk.ok()) return bk;
    for (const char* key : {"center_m", "size_m", "height_m"}) {
      if (!box[key]) return r.Error(box, bpath, absl::StrCat("needs ", key));
    }
    if (node["height_m"]) {
      return r.Error(node["height_m"], path + ".height_m",
                     "must not be given with box (use box.height_m)");
    }
    geo::Vec2 center, size;
    SIMCOV_ASSIGN(center, r.Pair(box["center_m"], bpath + ".center_m"));
    SIMCOV_ASSIGN(size, r.Pair(box["size_m"], bpath + ".size_m"));
    for (int i = 0; i < 2; ++i) {
      if (size[i] <= 0) {
        return r.Error(box["size_m"][i],
                       absl::StrCat(bpath, ".size_m[", i, "]"),
                       absl::StrCat("must be > 0, got ", size[i]));
      }
    }
    SIMCOV_ASSIGN(spec.height_m,
                  r.Positive(box["height_m"], bpath + ".height_m"));
    double yaw_deg = 0;
    if (box["yaw_deg"]) {
      SIMCOV_ASSIGN(yaw_deg, r.Number(box["yaw_deg"], bpath + ".yaw_deg"));
    }
    spec.footprint = geo::BoxFootprint(center, size, yaw_deg * kPi / 180);
  } else {
    const YAML::Node fp = node["footprint_m"];
    const std::string fpath = path + ".footprint_m";
    if (!fp.IsSequence()) {
      return r.Error(
          fp, fpath,
          absl::StrCat("must be a list of [x, y], got ", Reader::Text(fp)));
    }
    for (size_t i = 0; i < fp.size(); ++i) {
      geo::Vec2 v;
      SIMCOV_ASSIGN(v, r.Pair(fp[i], absl::StrCat(fpath, "[", i, "]")));
      spec.footprint.push_back(v);
    }
    absl::Status simple = geo::CheckSimple(spec.footprint);
    if (!simple.ok()) {
      return r.Error(
          fp, fpath,
          absl::StrCat("must be a simple polygon: ", simple.message()));
    }
    spec.footprint = geo::MakeCounterClockwise(spec.footprint);
    if (!node["height_m"]) return r.Error(node, path, "needs height_m");
    SIMCOV_ASSIGN(spec.height_m,
                  r.Positive(node["height_m"], path + ".height_m"));
  }
  if (node["sway"]) {
    const YAML::Node sway = node["sway"];
    const std::string spath = path + ".sway";
    absl::Status sk =
        r.CheckKeys(sway, spath, {"amplitude_m", "period_s", "direction_deg"});
    if (!sk.ok()) return sk;
    if (!sway["amplitude_m"] || !sway["period_s"]) {
      return r.Error(sway, spath, "needs amplitude_m and period_s");
    }
    SIMCOV_ASSIGN(spec.sway.amplitude_m,
                  r.NonNegative(sway["amplitude_m"], spath + ".amplitude_m"));
    SIMCOV_ASSIGN(spec.sway.period_s,
                  r.Positive(sway["period_s"], spath + ".period_s"));
    if (sway["direction_deg"]) {
      SIMCOV_ASSIGN(spec.sway.direction_deg,
                    r.Number(sway["direction_deg"], spath + ".direction_deg"));
    }
    if (spec.sway.amplitude_m > 0.5 * spec.height_m) {
      return r.Error(
          sway["amplitude_m"], spath + ".amplitude_m",
          absl::StrCat("must be <= half the height (", 0.5 * spec.height_m,
                       "), got ", spec.sway.amplitude_m));
    }
  }
  if (node["appears_at_s"]) {
    SIMCOV_ASSIGN(spec.appears_at_s,
                  r.NonNegative(node["appears_at_s"], path + ".appears_at_s"));
  }
  return spec;
}

absl::StatusOr<YAML::Node> LoadYaml(std::string_view text,
                                    const std::string& source) {
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(
        source, ":", e.mark.line + 1, ": malformed YAML: ", e.msg));
  }
}

absl::StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError(absl::StrCat("cannot read file ", path));
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

double PolygonGap(const geo::Polygon& a, const geo::Polygon& b) {
  if (geo::PolygonsIntersect(a, b)) return 0;
  double best = std::numeric_limits<double>::infinity();
  for (const geo::Vec2& p : a)
    best = std::min(best, geo::DistanceToBoundary(b, p));
  for (const geo::Vec2& p : b)
    best = std::min(best, geo::DistanceToBoundary(a, p));
  return best;
}

std::string Describe(const ScenarioSpec& s, size_t index) {
  const bool obstacle = index >= s.objects.size();
  const size_t i = obstacle ? index - s.objects.size() : index;
  const ObjectSpec& o = obstacle ? s.obstacles[i] : s.objects[i];
  std::string out = absl::StrCat(obstacle ? "obstacles[" : "objects[", i, "]");
  if (!o.id.empty()) absl::StrAppend(&out, " (id '", o.id, "')");
  return out;
}

const ObjectSpec& ShapeAt(const ScenarioSpec& s, size_t index) {
  return index < s.objects.size() ? s.objects[index]
                                  : s.obstacles[index - s.objects.size()];
}

}  // namespace

absl::Status ValidateScenario(const ScenarioSpec& s) {
  const std::string& src =
      s.source.empty() ? std::string("scenario") : s.source;
  auto at = [&](int line, const std::string& msg) {
    return absl::InvalidArgumentError(absl::StrCat(src, ":", line, ": ", msg));
  };
  if (!std::isfinite(s.size_x_m) || s.size_x_m <= 0 ||
      !std::isfinite(s.size_y_m) || s.size_y_m <= 0) {
    return at(0, absl::StrCat("area size must be > 0, got ", s.size_x_m, " x ",
                              s.size_y_m));
  }
  if (s.objects.empty()) return at(0, "objects must list at least one object");
  const size_t n = s.objects.size() + s.obstacles.size();
  std::map<std::string, size_t> ids;
  for (size_t i = 0; i < n; ++i) {
    const ObjectSpec& o = ShapeAt(s, i);
    const std::string what = Describe(s, i);
    absl::Status simple = geo::CheckSimple(o.footprint);
    if (!simple.ok()) {
      return at(o.line, absl::StrCat(what,
                                     ".footprint_m must be a simple "
                                     "polygon: ",
                                     simple.message()));
    }
    if (!std::isfinite(o.height_m) || o.height_m <= 0) {
      return at(o.line,
                absl::StrCat(what, ".height_m must be > 0, got ", o.height_m));
    }
    if (i < s.objects.size() && o.id.empty()) {
      return at(o.line, absl::StrCat(what, " needs an id"));
    }
    if (!o.id.empty()) {
      auto [it, inserted] = ids.emplace(o.id, i);
      if (!inserted) {
        return at(o.line,
                  absl::StrCat(what, ".id '", o.id, "' is already used by ",
                               Describe(s, it->second)));
      }
    }
    for (const geo::Vec2& v : o.footprint) {
      if (std::abs(v.x()) > s.size_x_m / 2 ||
          std::abs(v.y()) > s.size_y_m / 2) {
        return at(o.line,
                  absl::StrFormat("%s lies outside the area: vertex [%g, %g] "
                                  "is beyond |x| <= %g, |y| <= %g",
                                  what, v.x(), v.y(), s.size_x_m / 2,
                                  s.size_y_m / 2));
      }
    }
    if (geo::PointInPolygon(o.footprint, geo::Vec2::Zero())) {
      return at(o.line,
                absl::StrCat(what, " covers the ground station at (0, 0)"));
    }
  }
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < i; ++j) {
      const ObjectSpec& a = ShapeAt(s, i);
      const ObjectSpec& b = ShapeAt(s, j);
      if (geo::PolygonsIntersect(a.footprint, b.footprint)) {
        return at(a.line,
                  absl::StrCat(Describe(s, i), " overlaps ", Describe(s, j)));
      }
    }
  }
  double last = 0;
  for (size_t i = 0; i < s.events.size(); ++i) {
    const EventSpec& e = s.events[i];
    if (!std::isfinite(e.at_s) || e.at_s < 0) {
      return at(e.line, absl::StrCat("events[", i, "].at_s must be >= 0, got ",
                                     e.at_s));
    }
    if (e.drone_fails < 1) {
      return at(e.line, absl::StrCat("events[", i,
                                     "].drone_fails must be a drone id >= 1, "
                                     "got ",
                                     e.drone_fails));
    }
    if (e.at_s < last) {
      return at(e.line, absl::StrCat("events[", i,
                                     "].at_s must not be before "
                                     "the previous event (",
                                     last, "), got ", e.at_s));
    }
    last = e.at_s;
  }
  return absl::OkStatus();
}

absl::StatusOr<ScenarioSpec> ParseScenario(std::string_view yaml_text,
                                           std::string_view source_name) {
  Reader r(source_name);
  absl::StatusOr<YAML::Node> loaded =
      LoadYaml(yaml_text, std::string(source_name));
  if (!loaded.ok()) return loaded.status();
  const YAML::Node root = *loaded;
  if (!root.IsMap()) {
    return r.ErrorAt(Reader::Line(root), "a scenario must be a mapping");
  }
  absl::Status keys =
      r.CheckKeys(root, "", {"name", "area", "objects", "obstacles", "events"});
  if (!keys.ok()) return keys;
  ScenarioSpec s;
  s.source = std::string(source_name);
  if (root["name"]) SIMCOV_ASSIGN(s.name, r.String(root["name"], "name"));
  if (!root["area"]) return r.ErrorAt(1, "area is required");
  const YAML::Node area = root["area"];
  absl::Status ak = r.CheckKeys(area, "area", {"size_x_m", "size_y_m"});
  if (!ak.ok()) return ak;
  if (!area["size_x_m"] || !area["size_y_m"]) {
    return r.Error(area, "area", "needs size_x_m and size_y_m");
  }
  SIMCOV_ASSIGN(s.size_x_m, r.Positive(area["size_x_m"], "area.size_x_m"));
  SIMCOV_ASSIGN(s.size_y_m, r.Positive(area["size_y_m"], "area.size_y_m"));
  if (!root["objects"]) return r.ErrorAt(1, "objects is required");
  for (const char* list : {"objects", "obstacles"}) {
    const YAML::Node items = root[list];
    if (!items) continue;
    if (!items.IsSequence()) {
      return r.Error(items, list,
                     absl::StrCat("must be a list, got ", Reader::Text(items)));
    }
    const bool objects = std::string(list) == "objects";
    for (size_t i = 0; i < items.size(); ++i) {
      absl::StatusOr<ObjectSpec> o =
          ReadShape(r, items[i], absl::StrCat(list, "[", i, "]"), objects);
      if (!o.ok()) return o.status();
      (objects ? s.objects : s.obstacles).push_back(*std::move(o));
    }
  }
  if (root["events"]) {
    const YAML::Node events = root["events"];
    if (!events.IsSequence()) {
      return r.Error(events, "events", "must be a list");
    }
    for (size_t i = 0; i < events.size(); ++i) {
      const YAML::Node e = events[i];
      const std::string path = absl::StrCat("events[", i, "]");
      absl::Status ek = r.CheckKeys(e, path, {"at_s", "drone_fails"});
      if (!ek.ok()) return ek;
      if (!e["at_s"] || !e["drone_fails"]) {
        return r.Error(e, path, "needs at_s and drone_fails");
      }
      EventSpec ev;
      ev.line = Reader::Line(e);
      SIMCOV_ASSIGN(ev.at_s, r.NonNegative(e["at_s"], path + ".at_s"));
      double id = 0;
      SIMCOV_ASSIGN(id, r.Number(e["drone_fails"], path + ".drone_fails"));
      if (id < 1 || id != std::floor(id) || id > 1e6) {
        return r.Error(e["drone_fails"], path + ".drone_fails",
                       absl::StrCat("must be a drone id >= 1, got ",
                                    Reader::Text(e["drone_fails"])));
      }
      ev.drone_fails = static_cast<int>(id);
      s.events.push_back(ev);
    }
  }
  absl::Status valid = ValidateScenario(s);
  if (!valid.ok()) return valid;
  return s;
}

absl::StatusOr<ScenarioSpec> LoadScenarioFile(const std::string& path) {
  absl::StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseScenario(*text, path);
}

absl::StatusOr<ObjectSpec> ParseObject(std::string_view yaml_text,
                                       std::string_view source_name) {
  Reader r(source_name);
  absl::StatusOr<YAML::Node> loaded =
      LoadYaml(yaml_text, std::string(source_name));
  if (!loaded.ok()) return loaded.status();
  return ReadShape(r, *loaded, "object", /*id_required=*/false);
}

absl::StatusOr<ObjectSpec> LoadObjectFile(const std::string& path) {
  absl::StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseObject(*text, path);
}

ScenarioTotals Summarize(const ScenarioSpec& s) {
  ScenarioTotals t;
  t.objects = static_cast<int>(s.objects.size());
  t.obstacles = static_cast<int>(s.obstacles.size());
  for (const ObjectSpec& o : s.objects) {
    t.wall_area_m2 += geo::Perimeter(o.footprint) * o.height_m;
    t.roof_area_m2 += std::abs(geo::SignedArea(o.footprint));
  }
  const size_t n = s.objects.size() + s.obstacles.size();
  t.min_gap_m = n > 1 ? std::numeric_limits<double>::infinity() : 0;
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < i; ++j) {
      t.min_gap_m = std::min(t.min_gap_m, PolygonGap(ShapeAt(s, i).footprint,
                                                     ShapeAt(s, j).footprint));
    }
  }
  return t;
}

std::string FormatSummary(const ScenarioSpec& s) {
  const ScenarioTotals t = Summarize(s);
  std::string out = absl::StrFormat(
      "scenario %s (%s)\narea %g m x %g m, centred on the ground station\n",
      s.name.empty() ? "(unnamed)" : s.name, s.source, s.size_x_m, s.size_y_m);
  absl::StrAppendFormat(&out, "%-3s %-16s %-9s %8s %9s %9s %s\n", "#", "id",
                        "kind", "height_m", "wall_m2", "roof_m2", "notes");
  const size_t n = s.objects.size() + s.obstacles.size();
  for (size_t i = 0; i < n; ++i) {
    const ObjectSpec& o = ShapeAt(s, i);
    const bool obstacle = i >= s.objects.size();
    std::string notes = absl::StrCat(o.footprint.size(), " vertices");
    if (o.sway.amplitude_m > 0) {
      absl::StrAppendFormat(&notes, ", sway %g m / %g s", o.sway.amplitude_m,
                            o.sway.period_s);
    }
    if (o.appears_at_s > 0) {
      absl::StrAppendFormat(&notes, ", appears at %g s", o.appears_at_s);
    }
    absl::StrAppendFormat(&out, "%-3d %-16s %-9s %8.1f %9.1f %9.1f %s\n",
                          static_cast<int>(i), o.id.empty() ? "-" : o.id,
                          obstacle ? "obstacle" : "object", o.height_m,
                          geo::Perimeter(o.footprint) * o.height_m,
                          std::abs(geo::SignedArea(o.footprint)), notes);
  }
  absl::StrAppendFormat(&out,
                        "%d objects, %d obstacles; object wall area %.1f m2, "
                        "roof area %.1f m2; narrowest gap %.1f m\n",
                        t.objects, t.obstacles, t.wall_area_m2, t.roof_area_m2,
                        t.min_gap_m);
  for (const EventSpec& e : s.events) {
    absl::StrAppendFormat(&out, "event: drone %d fails at %g s\n",
                          e.drone_fails, e.at_s);
  }
  return out;
}

std::string ToYaml(const ScenarioSpec& s) {
  std::string out;
  if (!s.name.empty()) absl::StrAppend(&out, "name: ", s.name, "\n");
  absl::StrAppendFormat(&out, "area: {size_x_m: %g, size_y_m: %g}\n",
                        s.size_x_m, s.size_y_m);
  auto shape = [&out](const ObjectSpec& o) {
    absl::StrAppend(&out, "  - ");
    if (!o.id.empty()) absl::StrAppend(&out, "id: ", o.id, "\n    ");
    absl::StrAppend(&out, "footprint_m: [");
    for (size_t i = 0; i < o.footprint.size(); ++i) {
      absl::StrAppendFormat(&out, "%s[%.3f, %.3f]", i ? ", " : "",
                            o.footprint[i].x(), o.footprint[i].y());
    }
    absl::StrAppendFormat(&out, "]\n    height_m: %g\n", o.height_m);
    if (o.sway.amplitude_m > 0) {
      absl::StrAppendFormat(
          &out,
          "    sway: {amplitude_m: %g, period_s: %g, direction_deg: %g}\n",
          o.sway.amplitude_m, o.sway.period_s, o.sway.direction_deg);
    }
    if (o.appears_at_s > 0) {
      absl::StrAppendFormat(&out, "    appears_at_s: %g\n", o.appears_at_s);
    }
  };
  absl::StrAppend(&out, "objects:\n");
  for (const ObjectSpec& o : s.objects) shape(o);
  if (!s.obstacles.empty()) {
    absl::StrAppend(&out, "obstacles:\n");
    for (const ObjectSpec& o : s.obstacles) shape(o);
  }
  if (!s.events.empty()) {
    absl::StrAppend(&out, "events:\n");
    for (const EventSpec& e : s.events) {
      absl::StrAppendFormat(&out, "  - {at_s: %g, drone_fails: %d}\n", e.at_s,
                            e.drone_fails);
    }
  }
  return out;
}

}  // namespace simcov::world
