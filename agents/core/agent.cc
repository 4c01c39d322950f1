#include "agents/core/agent.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <type_traits>
#include <variant>

namespace simcov::agent {

absl::StatusOr<std::unique_ptr<Agent>> Agent::Create(const Config& config) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  return std::make_unique<Agent>(config);
}

Agent::Agent(const Config& config)
    : ctx_(config),
      explored_(config.area_min_m, config.area_max_m, config.explored_cell_m) {}

// ---------------------------------------------------------------------------
// Step

TickOutput Agent::Step(const TickInput& in) {
  TickOutput out;
  ctx_.out = &out;
  if (ctx_.tick >= 0 && in.tick > ctx_.tick) {
    roles_.Advance(static_cast<double>(in.tick - ctx_.tick) * config_.tick_s);
  }
  ctx_.tick = in.tick;
  ctx_.self = in.self;
  if (!ctx_.self.alive) {
    ctx_.out->setpoint = motion_.Hover();
    ctx_.out = nullptr;
    return out;
  }

  HandleServiceResults(in);
  if (in.perception) HandlePerception(*in.perception);

  std::deque<Envelope> local;
  local.swap(ctx_.self_queue);
  for (const Envelope& e : local) HandleEnvelope(e);
  for (const Envelope& e : in.inbox) {
    if (e.from != config_.id) HandleEnvelope(e);
  }
  ctx_.NoteFailures();
  member_.MaybeBid();
  member_.RunTimers();
  auctioneer_.RunLedgers();
  auctioneer_.AdoptOrphans();
  auctioneer_.ReplanSkipped();
  auctioneer_.Run();
  Behave();
  MaybeHeartbeat();

  // Perceive every new frame, at most every perceive_period_ticks; a tick
  // without a frame does not use up the period.
  if (in.frame_ready &&
      ctx_.tick - last_perceive_tick_ >= config_.perceive_period_ticks) {
    out.perceive = true;
    last_perceive_tick_ = ctx_.tick;
  }
  out.done = config_.object_count > 0 &&
             static_cast<int>(ctx_.covered.size()) >= config_.object_count &&
             (!config_.end_explored ||
              explored_.Fraction() >= config_.explored_fraction_done);
  ctx_.out = nullptr;
  return out;
}

std::optional<Agent::Holding> Agent::holding() const {
  return member_.holding();
}

RoleMachine::Activity Agent::CurrentActivity() const {
  return {.observing = observer_.observing(),
          .in_team = member_.in_team(),
          .team_confirmed = member_.confirmed(),
          .bidding = member_.bidding(),
          .auctioning = auctioneer_.auctioning(),
          .fp_leader = FpLeader(config_, ctx_.failed) == config_.id};
}

// ---------------------------------------------------------------------------
// Inputs

void Agent::HandleServiceResults(const TickInput& in) {
  for (const AbstractResult& r : in.abstract_results) {
    observer_.OnAbstractResult(r);
  }
  for (const ComputeResult& r : in.compute_results) {
    if (!observer_.OnComputeResult(r)) auctioneer_.OnComputeResult(r);
  }
  // The camera took the image of a capture: ask perception whether it
  // shows the partition at the planned distance (the drone's own check).
  for (const Shutter& s : in.shutters) member_.OnShutter(s);
  for (const CaptureCheckResult& r : in.capture_checks) {
    member_.OnCaptureCheckResult(r);
  }
}

void Agent::HandlePerception(const PerceptionResult& p) {
  ctx_.last_perception = p;
  if (config_.end_explored) {
    CameraView view;
    view.position_m = p.camera_position_m;
    view.yaw_rad = p.camera_yaw_rad;
    view.pitch_rad = p.camera_pitch_rad;
    view.hfov_rad =
        2 * std::atan(config_.camera_width_px / 2 / config_.camera_focal_px);
    view.vfov_rad =
        2 * std::atan(config_.camera_height_px / 2 / config_.camera_focal_px);
    view.range_m = config_.camera_range_m;
    explored_.MarkView(view);
  }
  if (p.map_frame) motion_.OnFrame(*p.map_frame);
  std::vector<const Detection*> objects;
  for (const Detection& d : p.detections) {
    if (d.distance_m > config_.detection_range_m ||
        d.pixel_count < config_.min_detection_pixels) {
      continue;
    }
    if (d.cls == DetectionClass::kObject) objects.push_back(&d);
  }
  std::sort(objects.begin(), objects.end(),
            [](const Detection* a, const Detection* b) {
              return a->distance_m < b->distance_m;
            });
  observer_.OnObjects(objects, p);
}

void Agent::HandleEnvelope(const Envelope& e) {
  // Any message is a sign of life of its sender.
  if (e.from != config_.id) {
    ctx_.peers[e.from].heard_tick = ctx_.tick;
    member_.Heard(e.from);
    auctioneer_.Heard(e.from);
  }
  const DroneId from = e.from;
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, RoleRequest>) {
          member_.OnRoleRequest(from, m);
        } else if constexpr (std::is_same_v<T, RoleReply>) {
          auctioneer_.OnRoleReply(from, m);
        } else if constexpr (std::is_same_v<T, ConstellationOffer>) {
          auctioneer_.OnOffer(from, m);  // may yield to the older auction
          member_.OnOffer(from, m);
        } else if constexpr (std::is_same_v<T, Bid>) {
          auctioneer_.OnBid(from, m);
        } else if constexpr (std::is_same_v<T, Decision>) {
          member_.OnDecision(from, m);
        } else if constexpr (std::is_same_v<T, Ack>) {
          auctioneer_.OnAck(from, m);
        } else if constexpr (std::is_same_v<T, Confirm>) {
          member_.OnConfirm(from, m);
        } else if constexpr (std::is_same_v<T, Cancel>) {
          auctioneer_.OnCancel(from, m);
          member_.OnCancel(from, m);
        } else if constexpr (std::is_same_v<T, Release>) {
          auctioneer_.OnRelease(from, m);
          member_.OnRelease(from, m);
        } else if constexpr (std::is_same_v<T, ObjectAnnouncement>) {
          observer_.OnAnnouncement(from, m);
        } else if constexpr (std::is_same_v<T, Heartbeat>) {
          OnHeartbeat(from, e.sent_tick, m);
        } else if constexpr (std::is_same_v<T, Ready>) {
          member_.OnReady(from, m);
        } else if constexpr (std::is_same_v<T, CaptureAt>) {
          member_.OnCaptureAt(from, m);
        } else if constexpr (std::is_same_v<T, CaptureCheck>) {
          member_.OnCaptureCheck(from, m);
        }
      },
      e.payload);
}

void Agent::OnHeartbeat(DroneId from, int64_t sent_tick, const Heartbeat& m) {
  if (config_.end_explored && !m.explored.empty()) explored_.Merge(m.explored);
  Peer& peer = ctx_.peers[from];
  peer.state_tick = sent_tick;
  peer.position_m = m.position_m;
  peer.velocity_mps = m.velocity_mps;
  peer.role = m.role;
  peer.team_id = m.team_id;
  member_.OnHeartbeat(from, m);
  auctioneer_.OnHeartbeat(from, m);
}

// ---------------------------------------------------------------------------
// Outputs

void Agent::Behave() {
  if (member_.in_team()) {
    member_.Step();
    return;
  }
  if (observer_.observing()) {
    observer_.Step();
    return;
  }
  if (roles_.role() == Role::kAuction) {
    // The auctioneer waits for bids and acknowledgments.
    ctx_.out->setpoint = motion_.HoverAtCruise();
    return;
  }
  if (config_.variant == Variant::kFP &&
      !FpTeam(config_, ctx_.failed).empty() &&
      FpLeader(config_, ctx_.failed) != config_.id) {
    ctx_.out->setpoint = motion_.FollowLeader();
    return;
  }
  ctx_.out->setpoint = motion_.Explore();
}

void Agent::MaybeHeartbeat() {
  // Every drone shares its state four times per message period, so that
  // peers' avoidance (ORCA) works on positions at most a quarter of it old,
  // and every tick while a peer is within the avoidance's reach.
  const double period_s = motion_.PeerInAvoidanceRange()
                              ? config_.tick_s
                              : config_.message_period_s / 4;
  if (ctx_.tick - last_heartbeat_tick_ >= config_.Ticks(period_s)) {
    Heartbeat h;
    h.position_m = ctx_.self.position_m;
    h.velocity_mps = ctx_.self.velocity_mps;
    h.role = roles_.role();
    h.leases = auctioneer_.RenewLeases();
    member_.ApplyOwnLeases(h.leases);  // a self-member renews directly
    const TeamStatus team = member_.status();
    h.team_id = team.team_id;
    h.team_progress = team.progress;
    h.in_team = team.member && team.confirmed;
    h.team_items = h.in_team ? team.limit : 0;
    h.team_skipped = team.skipped;
    if (config_.end_explored) h.explored = explored_.bits();
    ctx_.Broadcast(h, /*loopback=*/false);
    last_heartbeat_tick_ = ctx_.tick;
  }
  // Re-announce own objects: often while observing, rarely afterwards.
  const int64_t announce_ticks =
      config_.Ticks((observer_.observing() ? 2 : 5) * config_.message_period_s);
  if (ctx_.tick - last_announce_tick_ >= announce_ticks) {
    observer_.Announce();
    auctioneer_.Announce();
    last_announce_tick_ = ctx_.tick;
  }
}

// ---------------------------------------------------------------------------
// The parts' hosts

ComputeRequest Agent::MakeComputeRequest(RequestId request, ObjectId id,
                                         const geo::ObjectModel& model,
                                         int parallel_teams) const {
  return auctioneer_.MakeComputeRequest(request, id, model, parallel_teams);
}

void Agent::ObjectPlanned(ObjectId id, const geo::ObjectModel& model,
                          const ConstellationPlan& plan) {
  auctioneer_.AddObservedObject(id, model, plan);
}

double Agent::OwnLoadS() const { return auctioneer_.OwnLoadS(); }

void Agent::NoteSkipped(TeamId team, int item_index,
                        const std::vector<geo::Vec2>& seen_points_m) {
  auctioneer_.NoteSkipped(team, item_index, seen_points_m);
}

bool Agent::auctioning() const { return auctioneer_.auctioning(); }

bool Agent::observing() const { return observer_.observing(); }

TeamStatus Agent::team_status() const { return member_.status(); }

std::optional<ObjectId> Agent::observed_object() const {
  return observer_.object_id();
}

void Agent::HeartbeatNow() { last_heartbeat_tick_ = -1000000; }

std::string_view PayloadName(const Payload& payload) {
  static constexpr std::string_view kNames[] = {"role_request",
                                                "role_reply",
                                                "constellation_offer",
                                                "bid",
                                                "decision",
                                                "ack",
                                                "confirm",
                                                "cancel",
                                                "release",
                                                "object_announcement",
                                                "heartbeat",
                                                "ready",
                                                "capture_at",
                                                "capture_check"};
  return kNames[payload.index()];
}

}  // namespace simcov::agent
