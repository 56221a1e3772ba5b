#include "poise/render/viewer_input.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace poise::render {
namespace {

constexpr double kMaxElevationDeg = 89.0;  // the orbit camera degenerates at +-90

// Horizontal unit vector of `v` (v must not be vertical).
Eigen::Vector3d horizontal(const Eigen::Vector3d& v) {
  return Eigen::Vector3d(v.x(), v.y(), 0.0).normalized();
}

}  // namespace

ViewerInput::ViewerInput(Camera camera, ViewerInputConfig config)
    : camera_(camera), config_(config) {
  if (!(config.fovy_deg > 0.0 && config.fovy_deg < 180.0)) {
    throw std::invalid_argument("ViewerInputConfig::fovy_deg must be in (0, 180), got " +
                                std::to_string(config.fovy_deg));
  }
  if (config.push_impulse_Ns < 0.0) {
    throw std::invalid_argument("ViewerInputConfig::push_impulse_Ns must be >= 0, got " +
                                std::to_string(config.push_impulse_Ns));
  }
}

void ViewerInput::set_window_size(int width_px, int height_px) {
  if (width_px > 0 && height_px > 0) {  // a minimised window reports 0x0: keep the last size
    width_px_ = width_px;
    height_px_ = height_px;
  }
}

void ViewerInput::set_target(std::optional<Eigen::Vector3d> target_world) {
  if (!dragging_target_)
    target_world_ = target_world;  // while dragging, ours is the newest
}

ViewerCommand ViewerInput::handle_key(Key key, Modifiers /*modifiers*/) {
  using Kind = ViewerCommand::Kind;
  const Eigen::Vector3d forward_h = horizontal(camera_forward_world(camera_));
  const Eigen::Vector3d right_h = horizontal(camera_right_world(camera_));
  const double impulse = config_.push_impulse_Ns;
  switch (key) {
    case Key::kSpace:
      paused_ = !paused_;
      return {Kind::kTogglePause, {}};
    case Key::kPeriod:
      paused_ = true;  // stepping only makes sense with the clock stopped
      return {Kind::kStep, {}};
    case Key::kBackspace:
      return {Kind::kReset, {}};
    case Key::kUp:
      return {Kind::kPush, impulse * forward_h};
    case Key::kDown:
      return {Kind::kPush, -impulse * forward_h};
    case Key::kRight:
      return {Kind::kPush, impulse * right_h};
    case Key::kLeft:
      return {Kind::kPush, -impulse * right_h};
    case Key::kF:
      following_ = !following_;
      return {};
    case Key::kW:
    case Key::kS:
    case Key::kA:
    case Key::kD:
    case Key::kQ:
    case Key::kE:
    case Key::kX: {
      const ViewerInputConfig& c = config_;
      const auto bump = [](double value, double step, double limit) {
        return std::clamp(value + step, -limit, limit);
      };
      if (key == Key::kW || key == Key::kS)
        walk_.x() = bump(walk_.x(), key == Key::kW ? c.walk_speed_step : -c.walk_speed_step,
                         c.max_walk_speed);
      else if (key == Key::kA || key == Key::kD)
        walk_.y() = bump(walk_.y(), key == Key::kA ? c.side_speed_step : -c.side_speed_step,
                         c.max_side_speed);
      else if (key == Key::kQ || key == Key::kE)
        walk_.z() =
            bump(walk_.z(), key == Key::kQ ? c.yaw_rate_step : -c.yaw_rate_step, c.max_yaw_rate);
      else
        walk_.setZero();
      return {Kind::kWalk, walk_};
    }
    case Key::kEscape:
      return {Kind::kQuit, {}};
    case Key::kOther:
      break;
  }
  return {};
}

ViewerCommand ViewerInput::handle_button(MouseButton button, bool pressed, double x_px, double y_px,
                                         Modifiers modifiers) {
  if (!pressed) {
    if (held_button_ == button) {
      held_button_.reset();
      dragging_target_ = false;
    }
    return {};
  }
  held_button_ = button;
  last_cursor_px_ = {x_px, y_px};
  dragging_target_ = false;
  if (button != MouseButton::kLeft || !target_world_)
    return {};
  if (modifiers.control) {  // ctrl+click: put the target under the cursor right away
    dragging_target_ = true;
    return drag_target_to(x_px, y_px, modifiers.shift);
  }
  const std::optional<Eigen::Vector2d> target_px = project(*target_world_);
  if (target_px && (*target_px - Eigen::Vector2d(x_px, y_px)).norm() <= config_.pick_radius_px) {
    dragging_target_ = true;
  }
  return {};
}

ViewerCommand ViewerInput::handle_drag(double x_px, double y_px, Modifiers modifiers) {
  if (!held_button_)
    return {};
  const Eigen::Vector2d delta_px = Eigen::Vector2d(x_px, y_px) - last_cursor_px_;
  last_cursor_px_ = {x_px, y_px};
  if (dragging_target_)
    return drag_target_to(x_px, y_px, modifiers.shift);
  if (*held_button_ == MouseButton::kLeft) {  // orbit
    camera_.azimuth_deg -= config_.rotate_deg_per_px * delta_px.x();
    camera_.elevation_deg =
        std::clamp(camera_.elevation_deg - config_.rotate_deg_per_px * delta_px.y(),
                   -kMaxElevationDeg, kMaxElevationDeg);
  } else if (*held_button_ == MouseButton::kRight) {  // pan in the horizontal plane
    const double tan_half = std::tan(0.5 * config_.fovy_deg * std::numbers::pi / 180.0);
    const double metres_per_px = 2.0 * camera_.distance * tan_half / height_px_;
    const Eigen::Vector3d forward_h = horizontal(camera_forward_world(camera_));
    const Eigen::Vector3d right_h = horizontal(camera_right_world(camera_));
    camera_.lookat_world -= metres_per_px * (delta_px.x() * right_h - delta_px.y() * forward_h);
    following_ = false;  // the user chose where to look
  }
  return {};
}

void ViewerInput::handle_scroll(double steps) {
  camera_.distance = std::max(config_.min_distance,
                              camera_.distance * std::pow(config_.zoom_per_scroll_step, steps));
}

std::optional<Eigen::Vector2d> ViewerInput::project(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d p_eye = p_world - camera_eye_world(camera_);
  const double depth = p_eye.dot(camera_forward_world(camera_));
  if (depth <= 1e-9)
    return std::nullopt;
  const double tan_half = std::tan(0.5 * config_.fovy_deg * std::numbers::pi / 180.0);
  const double aspect = static_cast<double>(width_px_) / height_px_;
  const double ndc_x = p_eye.dot(camera_right_world(camera_)) / depth / (tan_half * aspect);
  const double ndc_y = p_eye.dot(camera_up_world(camera_)) / depth / tan_half;
  return Eigen::Vector2d(0.5 * (ndc_x + 1.0) * width_px_, 0.5 * (1.0 - ndc_y) * height_px_);
}

Eigen::Vector3d ViewerInput::ray_direction_world(double x_px, double y_px) const {
  const double tan_half = std::tan(0.5 * config_.fovy_deg * std::numbers::pi / 180.0);
  const double aspect = static_cast<double>(width_px_) / height_px_;
  const double ndc_x = 2.0 * x_px / width_px_ - 1.0;
  const double ndc_y = 1.0 - 2.0 * y_px / height_px_;
  return (camera_forward_world(camera_) + ndc_x * tan_half * aspect * camera_right_world(camera_) +
          ndc_y * tan_half * camera_up_world(camera_))
      .normalized();
}

ViewerCommand ViewerInput::drag_target_to(double x_px, double y_px, bool vertical) {
  const Eigen::Vector3d eye = camera_eye_world(camera_);
  const Eigen::Vector3d ray = ray_direction_world(x_px, y_px);
  // The target moves in a plane through its current position: horizontal, or (shift) vertical
  // and facing the camera; it lands where the cursor's ray meets that plane.
  const Eigen::Vector3d normal =
      vertical ? horizontal(camera_forward_world(camera_)) : Eigen::Vector3d::UnitZ();
  const double along = normal.dot(ray);
  if (std::abs(along) < 1e-6)
    return {};  // ray parallel to the plane (cursor at the horizon)
  const double s = normal.dot(*target_world_ - eye) / along;
  if (s <= 0.0)
    return {};  // the plane is behind the camera along this ray
  target_world_ = eye + s * ray;
  return {ViewerCommand::Kind::kMoveTarget, *target_world_};
}

}  // namespace poise::render
