// The interactive viewer's input handling as a pure state machine (no window, no OpenGL), so it
// can be unit-tested: keys and mouse events in, commands for the running scenario out.
#pragma once

#include <Eigen/Core>

#include <optional>

#include "poise/render/camera.hpp"

namespace poise::render {

enum class Key { kSpace, kPeriod, kBackspace, kLeft, kRight, kUp, kDown, kEscape, kF, kOther };
enum class MouseButton { kLeft, kRight, kMiddle };
struct Modifiers {
  bool shift = false;
  bool control = false;
};

struct ViewerCommand {
  enum class Kind { kNone, kTogglePause, kStep, kReset, kPush, kMoveTarget, kQuit };
  Kind kind = Kind::kNone;
  // kPush: impulse on the torso, N*s, world frame. kMoveTarget: new hand target, world frame.
  Eigen::Vector3d vector_world = Eigen::Vector3d::Zero();
};

struct ViewerInputConfig {
  double push_impulse_Ns = 15.0;
  double pick_radius_px = 30.0;  // a press this close to the target's image grabs it
  double fovy_deg = 45.0;        // the model's visual/global/fovy
  double rotate_deg_per_px = 0.3;
  double zoom_per_scroll_step = 0.9;
  double min_distance = 0.3;
};

// Mouse: press on the target and drag moves it in the horizontal plane through it (with shift:
// in the vertical plane facing the camera); left-drag elsewhere orbits, right-drag pans, wheel
// zooms. Keys: space pause, '.' one tick (pauses), backspace reset, arrows push the torso in the
// camera's horizontal frame (up = away from the viewer), F toggles following the robot, Esc quits.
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
  std::optional<MouseButton> held_button_;
  Eigen::Vector2d last_cursor_px_ = Eigen::Vector2d::Zero();
};

}  // namespace poise::render
