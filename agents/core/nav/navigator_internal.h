// Constants and small helpers shared by the navigator's files
// (navigator.cc: goals, plans and paths; navigator_control.cc: the
// setpoint along the path, holds, back-offs and Steer). Not part of the
// navigator's interface.
#ifndef SIMCOV_AGENTS_CORE_NAV_NAVIGATOR_INTERNAL_H_
#define SIMCOV_AGENTS_CORE_NAV_NAVIGATOR_INTERNAL_H_

#include <cmath>
#include <limits>

#include "world/geometry.h"

namespace simcov::agent::nav {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
// The optimistic plan's horizon: no unknown column is near enough to block.
inline constexpr double kNoHorizonM = 1e-3;
inline constexpr double kLookaheadM = 1.5;  // aim this far ahead on the leg
inline constexpr double kLevelToleranceM = 0.5;  // level legs start this near z
inline constexpr double kVerticalDoneM =
    0.3;                                    // a climb or descent ends this near
inline constexpr double kSwitchM = 0.3;     // a turn is taken this near
inline constexpr double kOffPathM = 2;      // re-plan when pushed this far off
inline constexpr double kMinReplanS = 0.5;  // ... at most this often
inline constexpr double kSnapM =
    0.5;  // re-plan from the path within this of it
inline constexpr double kStopGain = 1;        // speed per metre to a stop, 1/s
inline constexpr double kHoldSpeedMps = 0.5;  // corrections while holding
inline constexpr double kCornerHorizonM =
    40;  // turns and stops looked ahead for
inline constexpr double kPeerVerticalMarginM =
    1;  // ... beyond vertical_clear_m
// A path this much longer than the one through unseen space is a detour
// (x factor + metres); the drone waits this long in all, per goal, for the
// shorter way to be seen.
inline constexpr double kDetourFactor = 1.2;
inline constexpr double kDetourM = 4;
inline constexpr double kShortcutWaitS = 4;
// A drone moving this near the direction of its path is on it: the path's
// own check covers its motion.
inline constexpr double kOnPathRad = 0.2;
// The camera has turned: the gimbal has had this long, the yaw is this near.
inline constexpr double kGimbalSettleS = 0.5;
inline constexpr double kAlignedRad = 0.15;
inline constexpr double kBackOffMarginM = 0.5;  // beyond the clearance
// Of corner_deviation_m, at a turn whose outside is not clear.
inline constexpr double kTightCornerFraction = 0.3;
// Peers slower than this are planned round, within this range; they count
// as a thing this far above their altitude, m.
inline constexpr double kStillPeerMps = 0.5;
inline constexpr double kPeerPlanRangeM = 40;
inline constexpr double kPeerTopM = 1;
// A drone on its way held this slow (by ORCA, behind a peer) for this long
// plans again (round the peer).
inline constexpr double kStallMps = 0.2;
inline constexpr double kStallS = 1.5;
// The peer it is held behind is gone round this near (beyond the discs'
// reach plus the margin), in steps of this angle, rad.
inline constexpr double kDetourReachM = 6;
inline constexpr double kDetourMarginM = 1;
inline constexpr double kDetourStepRad = M_PI / 6;

inline double Wrap(double a) {
  a = std::remainder(a, 2 * M_PI);
  if (a <= -M_PI) a += 2 * M_PI;
  return a;
}

inline geo::Vec2 Cap2(const geo::Vec2& v, double max) {
  const double n = v.norm();
  return n > max ? geo::Vec2(v * (max / n)) : v;
}

inline geo::Vec3 Cap3(const geo::Vec3& v, double max) {
  const double n = v.norm();
  return n > max ? geo::Vec3(v * (max / n)) : v;
}

inline double Heading(const geo::Vec2& d) { return std::atan2(d.y(), d.x()); }

inline geo::Vec3 At(const geo::Vec2& xy, double z) {
  return {xy.x(), xy.y(), z};
}

}  // namespace simcov::agent::nav

#endif  // SIMCOV_AGENTS_CORE_NAV_NAVIGATOR_INTERNAL_H_
