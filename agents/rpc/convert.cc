#include "agents/rpc/convert.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace simcov::agent {
namespace {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

v1::AssignedPartition PartitionToProto(const Partition& p) {
  v1::AssignedPartition out;
  out.set_id(p.id);
  out.set_surface_index(p.surface_index);
  out.set_kind(ToProto(p.kind));
  for (const geo::Vec3& c : p.corners_m) *out.add_corners() = ToProto(c);
  if (p.corner_vertex_m)
    *out.mutable_corner_vertex() = ToProto(*p.corner_vertex_m);
  for (const Viewpoint& v : p.viewpoints) {
    v1::Pose* pose = out.add_viewpoints();
    *pose->mutable_position() = ToProto(v.position_m);
    pose->set_yaw(v.yaw_rad);
    pose->set_pitch(v.pitch_rad);
  }
  return out;
}

absl::StatusOr<Partition> PartitionFromProto(const v1::AssignedPartition& p) {
  if (p.corners_size() != 4) {
    return absl::InvalidArgumentError(
        absl::StrCat("partition ", p.id(), ".corners must have 4 points, got ",
                     p.corners_size()));
  }
  Partition out;
  out.id = p.id();
  out.surface_index = p.surface_index();
  out.kind = FromProto(p.kind());
  for (int i = 0; i < 4; ++i) out.corners_m[i] = FromProto(p.corners(i));
  if (p.has_corner_vertex()) out.corner_vertex_m = FromProto(p.corner_vertex());
  for (const v1::Pose& pose : p.viewpoints()) {
    out.viewpoints.push_back(
        Viewpoint{FromProto(pose.position()), pose.yaw(), pose.pitch()});
  }
  return out;
}

// A heartbeat's explored bitmap: 1 m cells over a 2 km square.
constexpr size_t kMaxExploredBytes = 2000 * 2000 / 8;

// Constellation indices within a team: >= 0, at most kMaxTeamItems.
constexpr int kMaxTeamItems = 4096;
absl::StatusOr<std::vector<int>> ItemIndices(
    const google::protobuf::RepeatedField<int32_t>& in, const char* field,
    const v1::Envelope& e) {
  if (in.size() > kMaxTeamItems) {
    return absl::InvalidArgumentError(absl::StrCat(
        "envelope from drone ", e.from(), " seq ", e.seq(), ": ", field,
        " must have at most ", kMaxTeamItems, " entries, got ", in.size()));
  }
  std::vector<int> out;
  for (int i = 0; i < in.size(); ++i) {
    if (in[i] < 0 || in[i] >= kMaxTeamItems) {
      return absl::InvalidArgumentError(absl::StrCat(
          "envelope from drone ", e.from(), " seq ", e.seq(), ": ", field, "[",
          i, "] must be in [0, ", kMaxTeamItems, "), got ", in[i]));
    }
    out.push_back(in[i]);
  }
  return out;
}

// Seen surface points of a Ready or CaptureAt: finite, at most
// kMaxSeenPoints of them.
absl::StatusOr<std::vector<geo::Vec2>> SeenPoints(
    const google::protobuf::RepeatedPtrField<v1::Vec2>& in, const char* message,
    const v1::Envelope& e) {
  if (in.size() > kMaxSeenPoints) {
    return absl::InvalidArgumentError(
        absl::StrCat("envelope from drone ", e.from(), " seq ", e.seq(), ": ",
                     message, ".seen_points must have at most ", kMaxSeenPoints,
                     " points, got ", in.size()));
  }
  std::vector<geo::Vec2> out;
  out.reserve(in.size());
  for (int i = 0; i < in.size(); ++i) {
    if (!std::isfinite(in[i].x()) || !std::isfinite(in[i].y())) {
      return absl::InvalidArgumentError(
          absl::StrCat("envelope from drone ", e.from(), " seq ", e.seq(), ": ",
                       message, ".seen_points[", i, "] must be finite, got (",
                       in[i].x(), ", ", in[i].y(), ")"));
    }
    out.push_back(FromProto(in[i]));
  }
  return out;
}

}  // namespace

v1::Vec3 ToProto(const geo::Vec3& v) {
  v1::Vec3 out;
  out.set_x(v.x());
  out.set_y(v.y());
  out.set_z(v.z());
  return out;
}

v1::Vec2 ToProto(const geo::Vec2& v) {
  v1::Vec2 out;
  out.set_x(v.x());
  out.set_y(v.y());
  return out;
}

geo::Vec3 FromProto(const v1::Vec3& v) {
  return geo::Vec3(v.x(), v.y(), v.z());
}
geo::Vec2 FromProto(const v1::Vec2& v) { return geo::Vec2(v.x(), v.y()); }

absl::StatusOr<nav::MapFrame> FromProto(const v1::MapPoints& points,
                                        int64_t tick) {
  nav::MapFrame out;
  out.tick = tick;
  out.origin_m = FromProto(points.origin());
  if (!out.origin_m.allFinite()) {
    return absl::InvalidArgumentError("map_points.origin must be finite");
  }
  constexpr int32_t kMaxOffsetCm = 1'000'000;  // 10 km
  auto take = [&](const google::protobuf::RepeatedField<int32_t>& cm,
                  const char* field,
                  std::vector<geo::Vec3>& to) -> absl::Status {
    if (cm.size() % 3 != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("map_points.", field, " must hold x, y, z triples, got ",
                       cm.size(), " numbers"));
    }
    to.reserve(cm.size() / 3);
    for (int i = 0; i < cm.size(); i += 3) {
      for (int j = 0; j < 3; ++j) {
        if (cm[i + j] > kMaxOffsetCm || cm[i + j] < -kMaxOffsetCm) {
          return absl::InvalidArgumentError(absl::StrCat(
              "map_points.", field, "[", i + j,
              "] must be within 10 km of the origin, got ", cm[i + j], " cm"));
        }
      }
      to.push_back(out.origin_m +
                   0.01 * geo::Vec3(cm[i], cm[i + 1], cm[i + 2]));
    }
    return absl::OkStatus();
  };
  if (absl::Status s = take(points.hits_cm(), "hits_cm", out.hits_m); !s.ok()) {
    return s;
  }
  if (absl::Status s = take(points.ground_cm(), "ground_cm", out.ground_m);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = take(points.misses_cm(), "misses_cm", out.misses_m);
      !s.ok()) {
    return s;
  }
  return out;
}

v1::Role ToProto(Role role) {
  switch (role) {
    case Role::kExplore:
      return v1::ROLE_EXPLORE;
    case Role::kObserve:
      return v1::ROLE_OBSERVE;
    case Role::kAuction:
      return v1::ROLE_AUCTION;
    case Role::kCover:
      return v1::ROLE_COVER;
  }
  return v1::ROLE_UNSPECIFIED;
}

Role FromProto(v1::Role role) {
  switch (role) {
    case v1::ROLE_OBSERVE:
      return Role::kObserve;
    case v1::ROLE_AUCTION:
      return Role::kAuction;
    case v1::ROLE_COVER:
      return Role::kCover;
    default:
      return Role::kExplore;
  }
}

v1::Variant ToProto(Variant variant) {
  switch (variant) {
    case Variant::kAD:
      return v1::VARIANT_AD;
    case Variant::kOB:
      return v1::VARIANT_OB;
    case Variant::kSB:
      return v1::VARIANT_SB;
    case Variant::kFP:
      return v1::VARIANT_FP;
  }
  return v1::VARIANT_UNSPECIFIED;
}

v1::SurfaceKind ToProto(PartitionKind kind) {
  switch (kind) {
    case PartitionKind::kWall:
      return v1::SURFACE_KIND_WALL;
    case PartitionKind::kRoof:
      return v1::SURFACE_KIND_ROOF;
    case PartitionKind::kCorner:
      return v1::SURFACE_KIND_CORNER;
  }
  return v1::SURFACE_KIND_UNSPECIFIED;
}

PartitionKind FromProto(v1::SurfaceKind kind) {
  switch (kind) {
    case v1::SURFACE_KIND_ROOF:
      return PartitionKind::kRoof;
    case v1::SURFACE_KIND_CORNER:
      return PartitionKind::kCorner;
    default:
      return PartitionKind::kWall;
  }
}

v1::ObjectModel ToProto(const geo::ObjectModel& model) {
  v1::ObjectModel out;
  for (const geo::Vec2& v : model.footprint) *out.add_footprint() = ToProto(v);
  out.set_height(model.height_m);
  for (const geo::Wall& w : model.walls) {
    v1::Wall* wall = out.add_walls();
    *wall->mutable_start() = ToProto(w.start);
    *wall->mutable_end() = ToProto(w.end);
    wall->set_base_z(w.base_z_m);
    wall->set_height(w.height_m);
    *wall->mutable_normal() = ToProto(w.OutwardNormal());
  }
  return out;
}

geo::ObjectModel FromProto(const v1::ObjectModel& model) {
  geo::ObjectModel out;
  for (const v1::Vec2& v : model.footprint())
    out.footprint.push_back(FromProto(v));
  out.height_m = model.height();
  for (const v1::Wall& w : model.walls()) {
    out.walls.push_back(geo::Wall{FromProto(w.start()), FromProto(w.end()),
                                  w.base_z(), w.height()});
  }
  if (out.walls.empty() && !out.footprint.empty()) {
    out.walls = geo::WallsFromFootprint(out.footprint, out.height_m);
  }
  return out;
}

v1::Envelope ToProto(const Envelope& envelope, uint64_t seq) {
  v1::Envelope out;
  out.set_from(envelope.from);
  out.set_to(envelope.to);
  out.set_sent_tick(envelope.sent_tick);
  out.set_seq(seq);
  std::visit(Overloaded{
                 [&](const RoleRequest& m) {
                   out.mutable_role_request()->set_object_id(m.object_id);
                 },
                 [&](const RoleReply& m) {
                   auto* p = out.mutable_role_reply();
                   p->set_role(ToProto(m.role));
                   *p->mutable_position() = ToProto(m.position_m);
                   p->set_load_s(m.load_s);
                 },
                 [&](const ConstellationOffer& m) {
                   auto* p = out.mutable_offer();
                   p->set_auction_id(m.auction_id);
                   p->set_object_id(m.object_id);
                   p->set_variant(ToProto(m.variant));
                   p->set_k(m.k);
                   p->set_start_tick(m.start_tick);
                   for (const OfferedItem& item : m.items) {
                     auto* i = p->add_items();
                     i->set_partition_id(item.partition_id);
                     i->set_surface_index(item.surface_index);
                     *i->mutable_first_viewpoint() =
                         ToProto(item.first_viewpoint_m);
                   }
                 },
                 [&](const Bid& m) {
                   auto* p = out.mutable_bid();
                   p->set_auction_id(m.auction_id);
                   p->set_eta_s(m.eta_s);
                   p->set_load_s(m.load_s);
                   p->set_cost_s(m.cost_s);
                   *p->mutable_position() = ToProto(m.position_m);
                 },
                 [&](const Decision& m) {
                   auto* p = out.mutable_decision();
                   p->set_auction_id(m.auction_id);
                   p->set_object_id(m.object_id);
                   for (const TeamAssignment& team : m.teams) {
                     auto* t = p->add_teams();
                     t->set_team_id(team.team_id);
                     for (DroneId d : team.members) t->add_members(d);
                     for (const Partition& part : team.partitions) {
                       *t->add_partitions() = PartitionToProto(part);
                     }
                     t->set_delta_px_per_m(team.delta_px_per_m);
                   }
                   for (const geo::Vec2& v : m.object_footprint) {
                     *p->add_object_footprint() = ToProto(v);
                   }
                   p->set_object_height(m.object_height_m);
                 },
                 [&](const Ack& m) {
                   out.mutable_ack()->set_auction_id(m.auction_id);
                   out.mutable_ack()->set_team_id(m.team_id);
                 },
                 [&](const Confirm& m) {
                   auto* p = out.mutable_confirm();
                   p->set_auction_id(m.auction_id);
                   p->set_team_id(m.team_id);
                   p->set_lease_expiry_tick(m.lease_expiry_tick);
                 },
                 [&](const Cancel& m) {
                   out.mutable_cancel()->set_auction_id(m.auction_id);
                   out.mutable_cancel()->set_team_id(m.team_id);
                 },
                 [&](const Release& m) {
                   out.mutable_release()->set_team_id(m.team_id);
                   out.mutable_release()->set_progress(m.progress);
                   for (int i : m.skipped)
                     out.mutable_release()->add_skipped(i);
                 },
                 [&](const ObjectAnnouncement& m) {
                   auto* p = out.mutable_announcement();
                   p->set_object_id(m.object_id);
                   p->set_detected_tick(m.detected_tick);
                   *p->mutable_center() = ToProto(m.center_m);
                   p->set_radius(m.radius_m);
                   if (m.model) *p->mutable_model() = ToProto(*m.model);
                   p->set_withdrawn(m.withdrawn);
                   p->set_covered(m.covered);
                   p->set_released(m.released);
                 },
                 [&](const Heartbeat& m) {
                   auto* p = out.mutable_heartbeat();
                   *p->mutable_position() = ToProto(m.position_m);
                   *p->mutable_velocity() = ToProto(m.velocity_mps);
                   p->set_role(ToProto(m.role));
                   p->set_team_id(m.team_id);
                   p->set_team_progress(m.team_progress);
                   p->set_in_team(m.in_team);
                   p->set_team_items(m.team_items);
                   p->set_explored(m.explored);
                   for (int i : m.team_skipped) p->add_team_skipped(i);
                   for (const Lease& lease : m.leases) {
                     auto* l = p->add_leases();
                     l->set_team_id(lease.team_id);
                     l->set_expiry_tick(lease.expiry_tick);
                     l->set_keep_items(lease.keep_items);
                   }
                 },
                 [&](const Ready& m) {
                   out.mutable_ready()->set_team_id(m.team_id);
                   out.mutable_ready()->set_item_index(m.item_index);
                   out.mutable_ready()->set_blocked(m.blocked);
                   for (const geo::Vec2& q : m.seen_points_m) {
                     *out.mutable_ready()->add_seen_points() = ToProto(q);
                   }
                 },
                 [&](const CaptureAt& m) {
                   auto* p = out.mutable_capture_at();
                   p->set_team_id(m.team_id);
                   p->set_item_index(m.item_index);
                   p->set_attempt(m.attempt);
                   p->set_capture_tick(m.capture_tick);
                   p->set_skip(m.skip);
                   for (const geo::Vec2& q : m.seen_points_m) {
                     *p->add_seen_points() = ToProto(q);
                   }
                   p->set_captured(m.captured);
                 },
                 [&](const CaptureCheck& m) {
                   auto* p = out.mutable_capture_check();
                   p->set_team_id(m.team_id);
                   p->set_item_index(m.item_index);
                   p->set_attempt(m.attempt);
                   p->set_ok(m.ok);
                   p->set_matched_fraction(m.matched_fraction);
                 },
             },
             envelope.payload);
  return out;
}

absl::StatusOr<Envelope> FromProto(const v1::Envelope& e) {
  Envelope out;
  out.from = static_cast<DroneId>(e.from());
  out.to = static_cast<DroneId>(e.to());
  out.sent_tick = e.sent_tick();
  switch (e.payload_case()) {
    case v1::Envelope::kRoleRequest:
      out.payload = RoleRequest{e.role_request().object_id()};
      break;
    case v1::Envelope::kRoleReply: {
      const auto& p = e.role_reply();
      out.payload =
          RoleReply{FromProto(p.role()), FromProto(p.position()), p.load_s()};
      break;
    }
    case v1::Envelope::kOffer: {
      const auto& p = e.offer();
      ConstellationOffer m;
      m.auction_id = p.auction_id();
      m.object_id = p.object_id();
      switch (p.variant()) {
        case v1::VARIANT_OB:
          m.variant = Variant::kOB;
          break;
        case v1::VARIANT_SB:
          m.variant = Variant::kSB;
          break;
        case v1::VARIANT_FP:
          m.variant = Variant::kFP;
          break;
        default:
          m.variant = Variant::kAD;
      }
      m.k = p.k();
      m.start_tick = p.start_tick();
      for (const auto& item : p.items()) {
        m.items.push_back(OfferedItem{item.partition_id(), item.surface_index(),
                                      FromProto(item.first_viewpoint())});
      }
      out.payload = std::move(m);
      break;
    }
    case v1::Envelope::kBid: {
      const auto& p = e.bid();
      out.payload = Bid{p.auction_id(), p.eta_s(), p.load_s(), p.cost_s(),
                        FromProto(p.position())};
      break;
    }
    case v1::Envelope::kDecision: {
      const auto& p = e.decision();
      Decision m;
      m.auction_id = p.auction_id();
      m.object_id = p.object_id();
      for (const auto& t : p.teams()) {
        TeamAssignment team;
        team.team_id = t.team_id();
        for (uint32_t d : t.members())
          team.members.push_back(static_cast<DroneId>(d));
        for (const auto& part : t.partitions()) {
          absl::StatusOr<Partition> converted = PartitionFromProto(part);
          if (!converted.ok()) return converted.status();
          team.partitions.push_back(*std::move(converted));
        }
        team.delta_px_per_m = t.delta_px_per_m();
        m.teams.push_back(std::move(team));
      }
      for (const auto& v : p.object_footprint()) {
        m.object_footprint.push_back(FromProto(v));
      }
      m.object_height_m = p.object_height();
      out.payload = std::move(m);
      break;
    }
    case v1::Envelope::kAck:
      out.payload = Ack{e.ack().auction_id(), e.ack().team_id()};
      break;
    case v1::Envelope::kConfirm:
      out.payload = Confirm{e.confirm().auction_id(), e.confirm().team_id(),
                            e.confirm().lease_expiry_tick()};
      break;
    case v1::Envelope::kCancel:
      out.payload = Cancel{e.cancel().auction_id(), e.cancel().team_id()};
      break;
    case v1::Envelope::kRelease: {
      absl::StatusOr<std::vector<int>> skipped =
          ItemIndices(e.release().skipped(), "release.skipped", e);
      if (!skipped.ok()) return skipped.status();
      out.payload = Release{e.release().team_id(), e.release().progress(),
                            *std::move(skipped)};
    } break;
    case v1::Envelope::kAnnouncement: {
      const auto& p = e.announcement();
      ObjectAnnouncement m;
      m.object_id = p.object_id();
      m.detected_tick = p.detected_tick();
      m.center_m = FromProto(p.center());
      m.radius_m = p.radius();
      if (p.has_model()) m.model = FromProto(p.model());
      m.withdrawn = p.withdrawn();
      m.covered = p.covered();
      m.released = p.released();
      out.payload = std::move(m);
      break;
    }
    case v1::Envelope::kHeartbeat: {
      const auto& p = e.heartbeat();
      Heartbeat m;
      m.position_m = FromProto(p.position());
      m.velocity_mps = FromProto(p.velocity());
      m.role = FromProto(p.role());
      m.team_id = p.team_id();
      m.team_progress = p.team_progress();
      m.in_team = p.in_team();
      if (p.team_items() < 0) {
        return absl::InvalidArgumentError(
            absl::StrCat("heartbeat from drone ", e.from(),
                         ": team_items must be >= 0, got ", p.team_items()));
      }
      m.team_items = p.team_items();
      if (p.explored().size() > kMaxExploredBytes) {
        return absl::InvalidArgumentError(absl::StrCat(
            "heartbeat from drone ", e.from(), ": explored must be at most ",
            kMaxExploredBytes, " bytes, got ", p.explored().size()));
      }
      m.explored = p.explored();
      absl::StatusOr<std::vector<int>> skipped =
          ItemIndices(p.team_skipped(), "heartbeat.team_skipped", e);
      if (!skipped.ok()) return skipped.status();
      m.team_skipped = *std::move(skipped);
      for (const auto& lease : p.leases()) {
        if (lease.keep_items() < 0) {
          return absl::InvalidArgumentError(absl::StrCat(
              "heartbeat from drone ", e.from(), ": lease of team ",
              lease.team_id(), ": keep_items must be >= 0, got ",
              lease.keep_items()));
        }
        m.leases.push_back(
            Lease{lease.team_id(), lease.expiry_tick(), lease.keep_items()});
      }
      out.payload = std::move(m);
      break;
    }
    case v1::Envelope::kReady: {
      Ready m{
          e.ready().team_id(), e.ready().item_index(), e.ready().blocked(), {}};
      absl::StatusOr<std::vector<geo::Vec2>> points =
          SeenPoints(e.ready().seen_points(), "ready", e);
      if (!points.ok()) return points.status();
      m.seen_points_m = std::move(*points);
      out.payload = std::move(m);
      break;
    }
    case v1::Envelope::kCaptureAt: {
      const auto& p = e.capture_at();
      CaptureAt m{p.team_id(),      p.item_index(), p.attempt(),
                  p.capture_tick(), p.skip(),       {}};
      absl::StatusOr<std::vector<geo::Vec2>> points =
          SeenPoints(p.seen_points(), "capture_at", e);
      if (!points.ok()) return points.status();
      m.seen_points_m = std::move(*points);
      m.captured = p.captured();
      out.payload = std::move(m);
      break;
    }
    case v1::Envelope::kCaptureCheck: {
      const auto& p = e.capture_check();
      if (!(p.matched_fraction() >= 0 && p.matched_fraction() <= 1)) {
        return absl::InvalidArgumentError(
            absl::StrCat("capture_check from drone ", e.from(),
                         ": matched_fraction must be in [0, 1], got ",
                         p.matched_fraction()));
      }
      out.payload = CaptureCheck{p.team_id(), p.item_index(), p.attempt(),
                                 p.ok(), p.matched_fraction()};
      break;
    }
    case v1::Envelope::PAYLOAD_NOT_SET:
      return absl::InvalidArgumentError(absl::StrCat("envelope from drone ",
                                                     e.from(), " seq ", e.seq(),
                                                     " has no payload"));
  }
  return out;
}

}  // namespace simcov::agent
