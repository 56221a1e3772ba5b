#include "poise/wbc/reference.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

#include "poise/walk/gait.hpp"

namespace poise::wbc {

PointReference PointReference::fixed(const Eigen::Vector3d& p_world) {
  PointReference r;
  r.kind = Kind::kFixed;
  r.point = p_world;
  return r;
}

PointReference PointReference::held_waypoints(std::vector<Waypoint> waypoints) {
  PointReference r;
  r.kind = Kind::kWaypoints;
  r.waypoints = std::move(waypoints);
  return r;
}

bool PointReference::at(double t, Value& value) const {
  value.v.setZero();
  value.a.setZero();
  value.waypoint = -1;
  value.moving = false;
  if (override_world) {
    value.p = *override_world;
    return true;
  }
  switch (kind) {
    case Kind::kNone:
      return false;
    case Kind::kFixed:
      value.p = point;
      return true;
    case Kind::kWaypoints: {
      int index = -1;
      for (std::size_t i = 0; i < waypoints.size(); ++i) {
        // In force from the first tick whose time is >= t; the clock accumulates rounding, so
        // "at" allows walk::kTimeEpsilon (as the experiment's waypoints and the gait do).
        if (waypoints[i].t <= t + walk::kTimeEpsilon)
          index = static_cast<int>(i);
      }
      if (index < 0)
        return false;
      value.waypoint = index;
      const Waypoint& from = waypoints[static_cast<std::size_t>(index)];
      value.p = from.p_world;
      if (linear && index + 1 < static_cast<int>(waypoints.size())) {
        const Waypoint& to = waypoints[static_cast<std::size_t>(index) + 1];
        const double span = to.t - from.t;
        const double s = std::clamp((t - from.t) / span, 0.0, 1.0);
        value.p = from.p_world + s * (to.p_world - from.p_world);
        value.v = (to.p_world - from.p_world) / span;
        value.moving = true;
      }
      return true;
    }
    case Kind::kCircle: {
      const Eigen::Vector3d n = normal.normalized();
      Eigen::Vector3d e1 = Eigen::Vector3d::UnitX() - n.x() * n;
      if (e1.norm() < 1e-9)
        e1 = Eigen::Vector3d::UnitY() - n.y() * n;
      e1.normalize();
      const Eigen::Vector3d e2 = n.cross(e1);
      const double w = 2.0 * std::numbers::pi / period;
      const double phi = w * t + phase;
      const Eigen::Vector3d radial = std::cos(phi) * e1 + std::sin(phi) * e2;
      const Eigen::Vector3d tangent = -std::sin(phi) * e1 + std::cos(phi) * e2;
      value.p = center + radius * radial;
      value.v = radius * w * tangent;
      value.a = -radius * w * w * radial;
      value.moving = true;
      return true;
    }
  }
  return false;
}

}  // namespace poise::wbc
