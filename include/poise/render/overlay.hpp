// What the render module draws on top of the model: plain world-frame data, no controller types,
// so the dependency arrow points one way (experiment/app fill an Overlay, render draws it).
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace poise::render {

struct Rgba {
  float r = 1.0F, g = 1.0F, b = 1.0F, a = 1.0F;
};

// Default palette, so every caller draws the same thing in the same color.
namespace palette {
inline constexpr Rgba kPlannedFootstep{0.20F, 0.45F, 1.00F, 0.45F};
inline constexpr Rgba kCurrentSupport{0.15F, 0.85F, 0.25F, 0.65F};
inline constexpr Rgba kCop{1.00F, 0.55F, 0.00F, 1.00F};
inline constexpr Rgba kCapturePoint{0.90F, 0.05F, 0.05F, 1.00F};
inline constexpr Rgba kHandTarget{0.10F, 0.90F, 0.30F, 0.70F};
}  // namespace palette

// A horizontal rectangle lying on the ground (a footstep or a support polygon).
struct Rect {
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();  // z = height of the ground under it
  double yaw_world = 0.0;                                  // rad, about world z
  Eigen::Vector2d half_size = Eigen::Vector2d(0.1, 0.05);  // along its own x and y, m
  Rgba color = palette::kPlannedFootstep;
};

struct Overlay {
  std::vector<Rect> footsteps;              // planned footsteps and the current support
  std::vector<Eigen::Vector3d> cop_points;  // previewed CoP, world frame
  std::optional<Eigen::Vector3d> capture_point;
  std::optional<Eigen::Vector3d> hand_target;
  std::string status_line;  // drawn top-left (several lines allowed, '\n')
};

// Sizes of the overlay markers, in metres (chosen to be visible at 3-4 m camera distance).
struct OverlayStyle {
  double footstep_thickness = 0.004;  // boxes are this thick, resting on center_world.z
  double cop_radius = 0.015;
  double capture_point_radius = 0.03;
  double hand_target_radius = 0.04;
  double ground_clearance = 0.001;  // lift ground markers to avoid z-fighting with the floor
};

// Number of mjvGeom an overlay needs.
int overlay_geom_count(const Overlay& overlay);

}  // namespace poise::render
