// What the render module draws for one control tick, built from the controller's report.
// Shared by `poise view` and the runner's video recording (render knows nothing about wbc).
#pragma once

#include <cstdio>
#include <optional>
#include <string>

#include "poise/render/overlay.hpp"
#include "poise/robot/model.hpp"
#include "poise/wbc/controller.hpp"

namespace poise::app {

inline render::Rect footstep_rect(const walk::Footstep& step, const Eigen::Vector2d& half_size,
                                  const render::Rgba& color) {
  return render::Rect{Eigen::Vector3d(step.p_world.x(), step.p_world.y(), 0.0), step.yaw, half_size,
                      color};
}

// Soles held now (green), the planned footsteps (blue), the previewed CoP, the capture point
// and the hand target, on the floor (z = 0: the scenarios walk on flat ground).
inline render::Overlay tick_overlay(const robot::Model& model, const wbc::Controller& controller,
                                    const std::optional<Eigen::Vector3d>& hand_target_world,
                                    double t) {
  const wbc::TickReport& report = controller.report();
  const Eigen::Vector2d half_size = model.sole_half_size();
  // The support rectangles are drawn a little larger than the sole so they show around the foot
  // standing on them.
  constexpr double kSupportMargin = 0.015;  // m
  const Eigen::Vector2d support_half_size = half_size.array() + kSupportMargin;
  render::Overlay overlay;
  const robot::SoleContacts& held = controller.contacts();
  if (held.left) {
    overlay.footsteps.push_back(footstep_rect(controller.footholds().left, support_half_size,
                                              render::palette::kCurrentSupport));
  }
  if (held.right) {
    overlay.footsteps.push_back(footstep_rect(controller.footholds().right, support_half_size,
                                              render::palette::kCurrentSupport));
  }
  for (const walk::Footstep& step : report.planned_footsteps) {
    overlay.footsteps.push_back(footstep_rect(step, half_size, render::palette::kPlannedFootstep));
  }
  for (const Eigen::Vector2d& cop : report.previewed_cop) {
    overlay.cop_points.emplace_back(cop.x(), cop.y(), 0.0);
  }
  overlay.capture_point = Eigen::Vector3d(report.capture_point.x(), report.capture_point.y(), 0.0);
  overlay.hand_target = hand_target_world;
  char status[160];
  std::snprintf(status, sizeof status, "t = %.3f s   solve %.2f ms   %d it%s", t, report.solve_ms,
                report.iterations, report.ok ? "" : "   (fallback)");
  overlay.status_line = status;
  return overlay;
}

}  // namespace poise::app
