// `poise view SCENARIO`: runs a scenario in real time in a window (render::Viewer). The hand
// target can be dragged (the robot walks after it), arrow keys push the torso, W/S A/D Q/E set
// a walk_velocity task's command (X stops), space pauses,
// '.' steps one tick, backspace resets. The loop is experiment::ClosedLoop, the same as
// `poise run`'s, one tick per step().
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "command.hpp"
#include "poise/experiment/closed_loop.hpp"
#include "poise/experiment/runner.hpp"
#include "poise/render/viewer.hpp"
#include "poise/robot/model.hpp"
#include "poise/scenario/scenario.hpp"
#include "tick_overlay.hpp"

namespace {

using namespace poise;

// The viewer's window onto the closed loop: a dragged target replaces the scenario's waypoints
// from then on; pushes from the keyboard act at once. Runs past the scenario's duration, so it
// keeps no per-tick samples.
class ScenarioClient final : public render::ViewerClient {
 public:
  ScenarioClient(const scenario::Scenario& scenario, const robot::Model& model,
                 experiment::RunOptions options)
      : loop_(scenario, model, options) {}

  const mjData* data() const override { return loop_.simulator().mj(); }
  double time() const override { return loop_.time(); }
  double tick_period() const override { return loop_.control_period(); }
  bool finished() const override { return loop_.simulator().fall().fell; }
  void reset() override { loop_.reset(); }
  void step() override { loop_.step(); }
  void push(const Eigen::Vector3d& impulse_world) override { loop_.push(impulse_world); }
  std::optional<Eigen::Vector3d> target() const override { return loop_.hand_target(); }
  void set_target(const Eigen::Vector3d& target_world) override {
    loop_.set_hand_target(target_world);
  }
  // Every task that takes a velocity command (walk_velocity) gets the keyboard's.
  void set_walk_command(const Eigen::Vector3d& command) override {
    wbc::VelocityCommand c;
    c.velocity = command.head<2>();
    c.yaw_rate = command.z();
    loop_.set_velocity_command("", c);
  }

  render::Overlay overlay() const override {
    if (!loop_.has_ticked()) {
      render::Overlay overlay;
      overlay.hand_target = target();
      overlay.status_line = "t = 0.000 s   (not started)";
      return overlay;
    }
    render::Overlay overlay =
        app::tick_overlay(loop_.model(), loop_.controller(), target(), loop_.time());
    if (loop_.simulator().fall().fell)
      overlay.status_line += "\nFELL: " + loop_.simulator().fall().reason;
    return overlay;
  }

 private:
  experiment::ClosedLoop loop_;
};

struct ViewArgs {
  std::string scenario;
  std::string simulation;
  double impulse = 15.0;
  int width = 1280;
  int height = 800;
  double quit_after = 0.0;
  std::string screenshot;
};

int run_view(const ViewArgs& args) {
  const scenario::Scenario scenario = scenario::load(args.scenario);
  if (!render::Viewer::display_available()) {
    std::cerr << "poise view: no display here (DISPLAY/WAYLAND_DISPLAY unset or unusable).\n"
              << "Run it headless and watch the video instead:\n"
              << "  poise run " << args.scenario << " --video " << scenario.name << ".mp4\n";
    return 2;
  }
  const std::filesystem::path model_path =
      scenario.robot.empty() ? experiment::default_robot_model() : scenario.robot;
  const robot::Model model = robot::Model::load(model_path.string());
  experiment::RunOptions loop_options;
  loop_options.keep_samples = false;
  if (!args.simulation.empty())
    loop_options.simulation = scenario::parse_simulation_mode(args.simulation);
  ScenarioClient client(scenario, model, loop_options);

  render::ViewerOptions options;
  options.width = args.width;
  options.height = args.height;
  options.title = "poise view " + scenario.name;
  options.input.push_impulse_Ns = args.impulse;
  options.input.fovy_deg = model.mj()->vis.global.fovy;
  options.quit_after_s = args.quit_after;
  options.screenshot = args.screenshot;
  try {
    render::Viewer viewer(model.mj(), options);
    const long ticks = viewer.run(client);
    std::cout << "poise view: " << ticks << " ticks, t = " << client.time() << " s\n";
  } catch (const render::DisplayUnavailable& e) {
    std::cerr << "poise view: " << e.what() << "\nRun it headless instead:\n  poise run "
              << args.scenario << " --video " << scenario.name << ".mp4\n";
    return 2;
  }
  return 0;
}

const bool registered = poise::app::register_command({
    "view",
    "Run a scenario in real time in a window: drag the hand target, arrows push, space pauses",
    [](CLI::App& sub) -> std::function<int()> {
      auto args = std::make_shared<ViewArgs>();
      sub.add_option("scenario", args->scenario, "Scenario YAML file")
          ->required()
          ->check(CLI::ExistingFile);
      sub.add_option("--simulation", args->simulation, "Override the scenario: physics | ideal");
      sub.add_option("--impulse", args->impulse, "Arrow-key push on the torso, N*s")
          ->default_val(15.0)
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--width", args->width, "Window width, px")
          ->default_val(1280)
          ->check(CLI::Range(64, 8192));
      sub.add_option("--height", args->height, "Window height, px")
          ->default_val(800)
          ->check(CLI::Range(64, 8192));
      sub.add_option("--quit-after", args->quit_after,
                     "Close the window after this many wall seconds (0: never)")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--screenshot", args->screenshot,
                     "Save the last frame shown as PNG when closing");
      return [args] { return run_view(*args); };
    },
});

}  // namespace
