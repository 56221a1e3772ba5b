#include "poise/render/viewer.hpp"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "poise/render/camera.hpp"
#include "poise/render/offscreen.hpp"
#include "poise/render/png.hpp"

namespace poise::render {
namespace {

std::string& glfw_last_error() {
  static std::string text;
  return text;
}

void on_glfw_error(int code, const char* description) {
  glfw_last_error() = "GLFW error " + std::to_string(code) + ": " + description;
}

bool display_variable_set() {
  const char* x11 = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  return (x11 != nullptr && *x11 != '\0') || (wayland != nullptr && *wayland != '\0');
}

Key to_key(int glfw_key) {
  switch (glfw_key) {
    case GLFW_KEY_SPACE:
      return Key::kSpace;
    case GLFW_KEY_PERIOD:
      return Key::kPeriod;
    case GLFW_KEY_BACKSPACE:
      return Key::kBackspace;
    case GLFW_KEY_LEFT:
      return Key::kLeft;
    case GLFW_KEY_RIGHT:
      return Key::kRight;
    case GLFW_KEY_UP:
      return Key::kUp;
    case GLFW_KEY_DOWN:
      return Key::kDown;
    case GLFW_KEY_ESCAPE:
      return Key::kEscape;
    case GLFW_KEY_F:
      return Key::kF;
    case GLFW_KEY_W:
      return Key::kW;
    case GLFW_KEY_A:
      return Key::kA;
    case GLFW_KEY_S:
      return Key::kS;
    case GLFW_KEY_D:
      return Key::kD;
    case GLFW_KEY_Q:
      return Key::kQ;
    case GLFW_KEY_E:
      return Key::kE;
    case GLFW_KEY_X:
      return Key::kX;
    default:
      return Key::kOther;
  }
}

Modifiers to_modifiers(int glfw_mods) {
  return {(glfw_mods & GLFW_MOD_SHIFT) != 0, (glfw_mods & GLFW_MOD_CONTROL) != 0};
}

constexpr const char* kHelp =
    "drag target: move | arrows: push | W/S A/D Q/E: walk, X: stop | space: pause | .: step | "
    "backspace: reset | F: follow";

}  // namespace

struct Viewer::Impl {
  Impl(const mjModel* model, ViewerOptions opts)
      : options(std::move(opts)),
        scene(model, options.scene),
        input(options.camera, options.input),
        follow(model, options.follow_body, options.camera) {}

  ViewerOptions options;
  GLFWwindow* window = nullptr;
  mjrContext context{};
  Scene scene;
  ViewerInput input;
  FollowCamera follow;
  std::vector<ViewerCommand> pending;

  void queue(const ViewerCommand& command) {
    if (command.kind != ViewerCommand::Kind::kNone)
      pending.push_back(command);
  }
  Modifiers current_modifiers() const {
    return {glfwGetKey(window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
                glfwGetKey(window, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS,
            glfwGetKey(window, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS ||
                glfwGetKey(window, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS};
  }
  static Impl& of(GLFWwindow* w) { return *static_cast<Impl*>(glfwGetWindowUserPointer(w)); }
};

bool Viewer::display_available() {
  if (!display_variable_set())
    return false;
  glfwSetErrorCallback(on_glfw_error);
  if (glfwInit() != GLFW_TRUE)
    return false;
  glfwTerminate();
  return true;
}

Viewer::Viewer(const mjModel* model, ViewerOptions options) {
  if (!display_variable_set()) {
    throw DisplayUnavailable("no display: neither DISPLAY nor WAYLAND_DISPLAY is set");
  }
  glfwSetErrorCallback(on_glfw_error);
  if (glfwInit() != GLFW_TRUE) {
    throw DisplayUnavailable("cannot open the display (" + glfw_last_error() + ")");
  }
  impl_ = std::make_unique<Impl>(model, std::move(options));
  glfwWindowHint(GLFW_SAMPLES, 4);
  impl_->window = glfwCreateWindow(impl_->options.width, impl_->options.height,
                                   impl_->options.title.c_str(), nullptr, nullptr);
  if (impl_->window == nullptr) {
    impl_.reset();
    glfwTerminate();
    throw DisplayUnavailable("cannot create a window (" + glfw_last_error() + ")");
  }
  glfwMakeContextCurrent(impl_->window);
  glfwSwapInterval(1);
  mjr_defaultContext(&impl_->context);
  mjr_makeContext(model, &impl_->context, mjFONTSCALE_150);
  glfwSetWindowUserPointer(impl_->window, impl_.get());

  glfwSetKeyCallback(impl_->window, [](GLFWwindow* w, int key, int, int action, int mods) {
    if (action == GLFW_RELEASE)
      return;
    Impl& self = Impl::of(w);
    self.queue(self.input.handle_key(to_key(key), to_modifiers(mods)));
  });
  glfwSetMouseButtonCallback(impl_->window, [](GLFWwindow* w, int button, int action, int mods) {
    Impl& self = Impl::of(w);
    const MouseButton which = button == GLFW_MOUSE_BUTTON_RIGHT    ? MouseButton::kRight
                              : button == GLFW_MOUSE_BUTTON_MIDDLE ? MouseButton::kMiddle
                                                                   : MouseButton::kLeft;
    double x = 0.0;
    double y = 0.0;
    glfwGetCursorPos(w, &x, &y);
    self.queue(self.input.handle_button(which, action == GLFW_PRESS, x, y, to_modifiers(mods)));
  });
  glfwSetCursorPosCallback(impl_->window, [](GLFWwindow* w, double x, double y) {
    Impl& self = Impl::of(w);
    self.queue(self.input.handle_drag(x, y, self.current_modifiers()));
  });
  glfwSetScrollCallback(
      impl_->window, [](GLFWwindow* w, double, double dy) { Impl::of(w).input.handle_scroll(dy); });
}

Viewer::~Viewer() {
  if (!impl_)
    return;
  glfwMakeContextCurrent(impl_->window);
  mjr_freeContext(&impl_->context);
  glfwDestroyWindow(impl_->window);
  impl_.reset();
  glfwTerminate();
}

long Viewer::run(ViewerClient& client) {
  using Clock = std::chrono::steady_clock;
  using Kind = ViewerCommand::Kind;
  Impl& self = *impl_;
  long ticks = 0;
  const auto start_wall = Clock::now();
  auto last_wall = start_wall;
  double real_time_factor = 1.0;
  double t_before = client.time();
  bool last_frame = false;  // the frame drawn after a quit request: screenshot, then close
  while (!last_frame) {
    glfwPollEvents();
    last_frame = glfwWindowShouldClose(self.window) != 0;
    int window_w = 0;
    int window_h = 0;
    glfwGetWindowSize(self.window, &window_w, &window_h);
    self.input.set_window_size(window_w, window_h);

    for (const ViewerCommand& command : self.pending) {
      switch (command.kind) {
        case Kind::kStep:
          client.step();
          ++ticks;
          break;
        case Kind::kReset:
          client.reset();
          break;
        case Kind::kPush:
          client.push(command.vector_world);
          break;
        case Kind::kMoveTarget:
          client.set_target(command.vector_world);
          break;
        case Kind::kWalk:
          client.set_walk_command(command.vector_world);
          break;
        case Kind::kQuit:
          last_frame = true;
          break;
        case Kind::kTogglePause:
        case Kind::kNone:
          break;
      }
    }
    self.pending.clear();

    // Real time: advance the simulation by the wall time since the last frame, but at most
    // max_sim_per_frame_s so a slow controller falls behind instead of freezing the window.
    const auto now = Clock::now();
    if (self.options.quit_after_s > 0.0 &&
        std::chrono::duration<double>(now - start_wall).count() >= self.options.quit_after_s) {
      last_frame = true;
    }
    const double wall_dt = std::chrono::duration<double>(now - last_wall).count();
    last_wall = now;
    if (!self.input.paused() && !client.finished()) {
      const double budget = std::min(wall_dt, self.options.max_sim_per_frame_s);
      const double t_goal = client.time() + budget;
      while (client.time() + 0.5 * client.tick_period() < t_goal && !client.finished()) {
        client.step();
        ++ticks;
      }
    }
    if (wall_dt > 0.0) {
      // Simulated time per wall time over the last frames (stepping and drawing), smoothed.
      const double advanced = std::max(0.0, client.time() - t_before);  // a reset goes back
      const double factor = self.input.paused() ? 1.0 : advanced / wall_dt;
      real_time_factor += 0.1 * (factor - real_time_factor);
    }
    t_before = client.time();
    self.input.set_target(client.target());

    Camera camera = self.input.camera();
    if (self.input.following()) {
      const Camera& followed = self.follow.update(client.data(), client.time());
      camera.lookat_world.head<2>() = followed.lookat_world.head<2>();
      self.input.camera().lookat_world.head<2>() = camera.lookat_world.head<2>();
    }
    Overlay overlay = client.overlay();
    if (self.input.paused())
      overlay.status_line += "\nPAUSED";
    if (client.finished())
      overlay.status_line += "\nFINISHED (backspace: reset)";
    char factor_text[64];
    std::snprintf(factor_text, sizeof factor_text, "\nreal time x%.2f", real_time_factor);
    overlay.status_line += factor_text;

    int frame_w = 0;
    int frame_h = 0;
    glfwGetFramebufferSize(self.window, &frame_w, &frame_h);
    const mjrRect viewport{0, 0, frame_w, frame_h};
    self.scene.update(client.data(), overlay, camera);
    draw_scene(self.scene, self.context, viewport, overlay.status_line);
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, viewport, kHelp, nullptr, &self.context);
    if (last_frame && !self.options.screenshot.empty())
      save_window(viewport, self.options.screenshot);
    glfwSwapBuffers(self.window);
  }
  glfwSetWindowShouldClose(self.window, GLFW_TRUE);
  return ticks;
}

void Viewer::save_window(mjrRect viewport, const std::filesystem::path& path) const {
  const auto width = static_cast<std::size_t>(viewport.width);
  const auto height = static_cast<std::size_t>(viewport.height);
  std::vector<std::uint8_t> bottom_up(width * height * 3);
  mjr_readPixels(bottom_up.data(), nullptr, viewport, &impl_->context);
  std::vector<std::uint8_t> top_down(bottom_up.size());
  for (std::size_t row = 0; row < height; ++row) {
    std::copy_n(bottom_up.begin() + static_cast<std::ptrdiff_t>((height - 1 - row) * width * 3),
                width * 3, top_down.begin() + static_cast<std::ptrdiff_t>(row * width * 3));
  }
  write_png(path, top_down, viewport.width, viewport.height);
}

}  // namespace poise::render
