// `poise view SCENARIO`: runs a scenario in real time in a window (render::Viewer). The hand
// target can be dragged (the robot walks after it), arrow keys push the torso, space pauses,
// '.' steps one tick, backspace resets. The closed loop is the runner's tick (docs/experiment.md)
// written out here, because the viewer needs it one tick at a time and interactive.
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "command.hpp"
#include "poise/experiment/runner.hpp"
#include "poise/render/viewer.hpp"
#include "poise/robot/model.hpp"
#include "poise/scenario/scenario.hpp"
#include "poise/sim/simulator.hpp"
#include "poise/wbc/controller.hpp"
#include "tick_overlay.hpp"

namespace {

using namespace poise;
using experiment::to_robot_site;

constexpr double kTimeSlack = 1e-9;  // s; pushes/waypoints due at t apply at the first tick >= t

// The scenario's closed loop, one tick at a time, with the viewer's interventions: a dragged
// target replaces the scenario's waypoints from then on; pushes from the keyboard act at once.
class ScenarioClient final : public render::ViewerClient {
 public:
  ScenarioClient(scenario::Scenario scenario, const robot::Model& model, sim::SimConfig sim_config)
      : scenario_(std::move(scenario)),
        model_(model),
        sim_config_(sim_config),
        controller_config_(experiment::controller_config(scenario_)) {
    if (scenario_.hand_target)
      target_.site = to_robot_site(scenario_.hand_target->site);
    reset();
  }

  const mjData* data() const override { return sim_->mj(); }
  double time() const override { return sim_->time(); }
  double tick_period() const override { return sim_config_.control_period; }
  bool finished() const override { return sim_->fall().fell; }

  void reset() override {
    sim_ = std::make_unique<sim::Simulator>(model_, sim_config_);
    controller_ = std::make_unique<wbc::Controller>(model_, controller_config_);
    controller_->reset(sim_->time(), sim_->q(), sim_->v());
    dragged_target_.reset();
    next_push_ = 0;
    held_ = {};
    ticked_ = false;
  }

  void step() override {
    const double t = sim_->time();
    while (next_push_ < scenario_.pushes.size() &&
           scenario_.pushes[next_push_].t <= t + kTimeSlack) {
      const scenario::Push& push = scenario_.pushes[next_push_++];
      sim_->apply_impulse(to_robot_site(push.site), push.impulse_world, {held_.left, held_.right});
    }
    const std::optional<Eigen::Vector3d> target = current_target(t);
    if (target)
      target_.p_world = *target;
    controller_->tick(t, sim_->q(), sim_->v(), target ? &target_ : nullptr);
    held_ = controller_->contacts();
    ticked_ = true;
    sim_->step(controller_->tau(), controller_->qdd(), {held_.left, held_.right});
  }

  void push(const Eigen::Vector3d& impulse_world) override {
    sim_->apply_impulse(robot::Site::kTorso, impulse_world, {held_.left, held_.right});
  }

  std::optional<Eigen::Vector3d> target() const override { return current_target(sim_->time()); }

  void set_target(const Eigen::Vector3d& target_world) override {
    if (!scenario_.hand_target)
      return;  // no hand objective in this scenario: nothing to move
    dragged_target_ = target_world;
  }

  render::Overlay overlay() const override {
    if (!ticked_) {
      render::Overlay overlay;
      overlay.hand_target = target();
      overlay.status_line = "t = 0.000 s   (not started)";
      return overlay;
    }
    render::Overlay overlay = app::tick_overlay(model_, *controller_, target(), sim_->time());
    if (sim_->fall().fell)
      overlay.status_line += "\nFELL: " + sim_->fall().reason;
    return overlay;
  }

 private:
  std::optional<Eigen::Vector3d> current_target(double t) const {
    if (!scenario_.hand_target)
      return std::nullopt;
    if (dragged_target_)
      return dragged_target_;
    const int waypoint = scenario_.hand_target->active_index(t + kTimeSlack);
    if (waypoint < 0)
      return std::nullopt;
    return scenario_.hand_target->waypoints[static_cast<std::size_t>(waypoint)].position_world;
  }

  scenario::Scenario scenario_;
  robot::Model model_;
  sim::SimConfig sim_config_;
  wbc::ControllerConfig controller_config_;
  std::unique_ptr<sim::Simulator> sim_;
  std::unique_ptr<wbc::Controller> controller_;
  wbc::HandTarget target_;
  std::optional<Eigen::Vector3d> dragged_target_;
  std::size_t next_push_ = 0;
  wbc::ContactState held_;
  bool ticked_ = false;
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
  sim::SimConfig sim_config;
  const scenario::SimulationMode mode = args.simulation.empty()
                                            ? scenario.simulation
                                            : scenario::parse_simulation_mode(args.simulation);
  sim_config.mode =
      mode == scenario::SimulationMode::kPhysics ? sim::Mode::kPhysics : sim::Mode::kIdeal;
  ScenarioClient client(scenario, model, sim_config);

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
