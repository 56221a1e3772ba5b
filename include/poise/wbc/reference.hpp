// A point a task tracks or looks at: none, a fixed point, waypoints (held or linearly
// interpolated) or a circle; docs/wbc.md "Point references". Evaluated once per tick, no
// allocation.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace poise::wbc {

struct PointReference {
  enum class Kind { kNone, kFixed, kWaypoints, kCircle };
  struct Waypoint {
    double t = 0.0;                                     // s, controller clock
    Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  // m
  };
  Kind kind = Kind::kNone;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // kFixed
  std::vector<Waypoint> waypoints;                  // kWaypoints: strictly increasing t
  bool linear = false;  // kWaypoints: interpolate between waypoints (else jump and hold)
  // kCircle: p = center + radius (cos φ e₁ + sin φ e₂), φ = 2π t / period + phase, with e₁, e₂
  // an orthonormal basis of the plane normal to `normal` (e₁ along world x projected on the
  // plane, or world y if x is normal to it).
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double radius = 0.0, period = 1.0, phase = 0.0;
  // Set at run time (set_target of a task): replaces all of the above until cleared.
  std::optional<Eigen::Vector3d> override_world;

  struct Value {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();  // position
    Eigen::Vector3d v = Eigen::Vector3d::Zero();  // velocity (feed-forward; 0 when held)
    Eigen::Vector3d a = Eigen::Vector3d::Zero();  // acceleration (feed-forward)
    int waypoint = -1;                            // the waypoint in force (kWaypoints)
    bool moving = false;                          // v, a may be non-zero
  };
  // The reference at time t; false when there is none (kNone, or before the first waypoint).
  bool at(double t, Value& value) const;

  static PointReference fixed(const Eigen::Vector3d& p_world);
  static PointReference held_waypoints(std::vector<Waypoint> waypoints);
};

}  // namespace poise::wbc
