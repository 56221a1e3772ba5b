// A GLFW window that runs a scenario in real time. The app supplies a ViewerClient that owns the
// closed loop (sim + controller); the viewer paces it against the wall clock, draws it, and turns
// input into commands for it.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>

#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "poise/render/overlay.hpp"
#include "poise/render/scene.hpp"
#include "poise/render/viewer_input.hpp"

namespace poise::render {

// Thrown when no window can be opened (no display, no GLFW); the message says what to run instead.
class DisplayUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ViewerClient {
 public:
  virtual ~ViewerClient() = default;
  virtual const mjData* data() const = 0;  // the simulation's state, only read
  virtual double time() const = 0;         // sim time, s
  virtual double tick_period() const = 0;  // one step() advances this much, s
  virtual void step() = 0;                 // one control tick
  virtual void reset() = 0;
  virtual void push(const Eigen::Vector3d& impulse_world) = 0;  // N*s on the torso
  virtual std::optional<Eigen::Vector3d> target() const = 0;    // hand target, world
  virtual void set_target(const Eigen::Vector3d& target_world) = 0;
  // The walking command from the keyboard (forward m/s, left m/s, yaw rate rad/s, heading
  // frame); ignored by default.
  virtual void set_walk_command(const Eigen::Vector3d& command) { (void)command; }
  virtual Overlay overlay() const = 0;             // footsteps, CoP, capture point, status line
  virtual bool finished() const { return false; }  // e.g. fell: the viewer pauses
};

struct ViewerOptions {
  int width = 1280;
  int height = 800;
  std::string title = "poise view";
  std::string follow_body;  // empty: floating base
  Camera camera{};
  ViewerInputConfig input{};
  SceneOptions scene{.shadows = true};
  double max_sim_per_frame_s = 0.1;  // if the loop is slower than real time, fall behind
  double quit_after_s = 0.0;         // wall time after which the window closes; 0 = never
  std::filesystem::path screenshot;  // PNG of the last frame drawn before closing; empty = none
};

class Viewer {
 public:
  // Throws DisplayUnavailable if no window can be opened.
  Viewer(const mjModel* model, ViewerOptions options);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  // Runs until the window is closed or Esc. Returns the number of ticks stepped.
  long run(ViewerClient& client);

  // True when a display server is reachable (DISPLAY or WAYLAND_DISPLAY set and GLFW starts).
  static bool display_available();

 private:
  struct Impl;
  void save_window(mjrRect viewport, const std::filesystem::path& path) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace poise::render
