// The interactive viewer's input handling as a pure state machine (no window, no OpenGL), so it
// can be unit-tested: keys and mouse events in, commands for the running scenario out.
#pragma once

#include <Eigen/Core>

#include <optional>

#include "poise/render/camera.hpp"

namespace poise::render {

enum class Key {
  kSpace,
  kPeriod,
  kBackspace,
  kLeft,
  kRight,
  kUp,
  kDown,
  kEscape,
  kF,
  kW,
  kA,
  kS,
  kD,
  kQ,
  kE,
  kX,  // the walking command
  kOther
};
enum class MouseButton { kLeft, kRight, kMiddle };
struct Modifiers {
  bool shift = false;
  bool control = false;
};

struct ViewerCommand {
  enum class Kind { kNone, kTogglePause, kStep, kReset, kPush, kMoveTarget, kWalk, kQuit };
  Kind kind = Kind::kNone;
  // kPush: impulse on the torso, N*s, world frame. kMoveTarget: new hand target, world frame.
  // kWalk: the walking command (forward m/s, left m/s, yaw rate rad/s) in the robot's heading
  // frame.
  Eigen::Vector3d vector_world = Eigen::Vector3d::Zero();
};

struct ViewerInputConfig {
  double push_impulse_Ns = 15.0;
  double pick_radius_px = 30.0;  // a press this close to the target's image grabs it
  double fovy_deg = 45.0;        // the model's visual/global/fovy
  double rotate_deg_per_px = 0.3;
  double zoom_per_scroll_step = 0.9;
  double min_distance = 0.3;
  // The walking command's steps per key press and its limits (W/S forward, A/D left, Q/E yaw
  // rate, X stop).
  double walk_speed_step = 0.1;   // m/s
  double max_walk_speed = 0.5;    // m/s, forward and backward
  double side_speed_step = 0.05;  // m/s
  double max_side_speed = 0.2;    // m/s
  double yaw_rate_step = 0.1;     // rad/s
  double max_yaw_rate = 0.5;      // rad/s
};

// Mouse: press on the target and drag moves it in the horizontal plane through it (with shift:
// in the vertical plane facing the camera); left-drag elsewhere orbits, right-drag pans, wheel
// zooms. Keys: space pause, '.' one tick (pauses), backspace reset, arrows push the torso in the
// camera's horizontal frame (up = away from the viewer), F toggles following the robot, Esc quits.
// W/S, A/D and Q/E step the walking command's forward speed, sideways speed and yaw rate (Q: to
// the left), each within its limit, and X stops it; every change is a kWalk command.
class ViewerInput {
 public:
  ViewerInput(Camera camera, ViewerInputConfig config);

  void set_window_size(int width_px, int height_px);
  // The target as the scenario currently has it (the drag starts from there).
  void set_target(std::optional<Eigen::Vector3d> target_world);

  ViewerCommand handle_key(Key key, Modifiers modifiers = {});
  ViewerCommand handle_button(MouseButton button, bool pressed, double x_px, double y_px,
                              Modifiers modifiers = {});
  // Cursor motion (window pixels, origin top-left); acts only while a button is held.
  ViewerCommand handle_drag(double x_px, double y_px, Modifiers modifiers = {});
  void handle_scroll(double steps);

  bool paused() const { return paused_; }
  bool following() const { return following_; }
  bool dragging_target() const { return dragging_target_; }
  const Eigen::Vector3d& walk_command() const { return walk_; }  // forward, left, yaw rate
  const Camera& camera() const { return camera_; }
  Camera& camera() { return camera_; }
  const ViewerInputConfig& config() const { return config_; }

  // Window pixel of a world point, nullopt if behind the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_world) const;
  // World direction (unit) of the ray from the camera eye through a window pixel.
  Eigen::Vector3d ray_direction_world(double x_px, double y_px) const;

 private:
  ViewerCommand drag_target_to(double x_px, double y_px, bool vertical);

  Camera camera_;
  ViewerInputConfig config_;
  int width_px_ = 1280;
  int height_px_ = 800;
  std::optional<Eigen::Vector3d> target_world_;
  bool paused_ = false;
  bool following_ = true;
  bool dragging_target_ = false;
  Eigen::Vector3d walk_ = Eigen::Vector3d::Zero();
  std::optional<MouseButton> held_button_;
  Eigen::Vector2d last_cursor_px_ = Eigen::Vector2d::Zero();
};

}  // namespace poise::render
