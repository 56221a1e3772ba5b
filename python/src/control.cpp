// Stepping from Python: poise.ClosedLoop (experiment::ClosedLoop, the loop `poise run` and
// `poise view` drive), and its parts poise.Model and poise.Simulator (docs/python.md).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <string>

#include "bindings.hpp"
#include "poise/experiment/closed_loop.hpp"
#include "poise/experiment/runner.hpp"
#include "poise/robot/data_dir.hpp"
#include "poise/robot/model.hpp"
#include "poise/scenario/scenario.hpp"
#include "poise/sim/simulator.hpp"

namespace py = pybind11;

namespace poise::python {

namespace {

// "torso", "right_hand", ... (the scenario spelling; errors list the valid ones).
robot::Site to_site(const std::string& name) {
  return experiment::to_robot_site(scenario::parse_site_name(name));
}

const char* foot_name(walk::Foot foot) {
  return foot == walk::Foot::kLeft ? "left" : "right";
}

const char* phase_name(walk::Phase::Kind kind) {
  switch (kind) {
    case walk::Phase::Kind::kInitialDouble:
      return "initial_double";
    case walk::Phase::Kind::kSingle:
      return "single";
    case walk::Phase::Kind::kTransitionalDouble:
      return "transitional_double";
    case walk::Phase::Kind::kFinalDouble:
      return "final_double";
  }
  return "";
}

}  // namespace

// One controller tick's report (wbc::TickReport) as plain Python values, copied.
py::dict report_dict(const wbc::TickReport& report) {
  py::dict out;
  out["ok"] = report.ok;
  out["status"] = std::string(report.status);
  out["solve_ms"] = report.solve_ms;
  out["iterations"] = report.iterations;
  out["iteration_limit"] = report.iteration_limit;
  out["variables"] = report.variables;
  out["equalities"] = report.equalities;
  out["inequalities"] = report.inequalities;
  py::dict phase;
  phase["kind"] = phase_name(report.phase.kind);
  phase["support"] = foot_name(report.phase.support);
  phase["swing"] = foot_name(report.phase.swing);
  phase["step_index"] = report.phase.step_index;
  phase["t_start"] = report.phase.t_start;
  phase["t_end"] = report.phase.t_end;
  out["phase"] = phase;
  py::list steps;
  for (const walk::Footstep& step : report.planned_footsteps) {
    py::dict s;
    s["foot"] = foot_name(step.foot);
    s["position"] = Eigen::Vector2d(step.p_world);
    s["yaw"] = step.yaw;
    steps.append(s);
  }
  out["planned_footsteps"] = steps;
  out["cop"] = Eigen::Vector2d(report.cop_world);
  out["capture_point"] = Eigen::Vector2d(report.capture_point);
  Eigen::MatrixXd previewed(static_cast<Eigen::Index>(report.previewed_cop.size()), 2);
  for (std::size_t i = 0; i < report.previewed_cop.size(); ++i)
    previewed.row(static_cast<Eigen::Index>(i)) = report.previewed_cop[i].transpose();
  out["previewed_cop"] = previewed;
  py::list wrenches;
  for (const wbc::ContactWrench& w : report.wrenches) {
    py::dict d;
    d["in_contact"] = w.in_contact;
    d["force"] = Eigen::Vector3d(w.force_world);
    d["moment"] = Eigen::Vector3d(w.moment_world);
    d["cop"] = Eigen::Vector2d(w.cop_world);
    wrenches.append(d);
  }
  out["wrenches"] = wrenches;  // [left, right]
  out["level_violation"] = Eigen::VectorXd(report.level_violation);
  return out;
}

void bind_control(py::module_& m) {
  py::class_<robot::Model>(m, "Model", "A humanoid model (MJCF) with the sites Poise needs")
      .def_static(
          "load",
          [](const std::optional<std::filesystem::path>& path) {
            return robot::Model::load(path.value_or(robot::default_model_path()).string());
          },
          py::arg("path") = py::none(), "Loads an MJCF file (default: the HRP-2-like model)")
      .def_property_readonly("path", &robot::Model::path)
      .def_property_readonly("nq", &robot::Model::nq)
      .def_property_readonly("nv", &robot::Model::nv)
      .def_property_readonly("num_actuated", &robot::Model::num_actuated)
      .def_property_readonly("mass", &robot::Model::mass)
      .def_property_readonly("timestep", &robot::Model::timestep)
      .def_property_readonly("actuated_joint_names", &robot::Model::actuated_joint_names)
      .def_property_readonly("q_min", &robot::Model::q_min)
      .def_property_readonly("q_max", &robot::Model::q_max)
      .def_property_readonly("tau_max", &robot::Model::tau_max)
      .def("keyframe", &robot::Model::keyframe, py::arg("name"), "qpos of a keyframe");

  py::class_<sim::Simulator>(m, "Simulator",
                             "The simulated robot: MuJoCo physics with torques, or the ideal "
                             "integration of the controller's accelerations (docs/sim.md)")
      .def(py::init([](const robot::Model& model, const std::string& simulation,
                       double control_period) {
             sim::SimConfig config;
             config.mode =
                 scenario::parse_simulation_mode(simulation) == scenario::SimulationMode::kPhysics
                     ? sim::Mode::kPhysics
                     : sim::Mode::kIdeal;
             config.control_period = control_period;
             return std::make_unique<sim::Simulator>(model, config);
           }),
           py::arg("model"), py::arg("simulation") = "physics",
           py::arg("control_period") = sim::SimConfig{}.control_period,
           "Starts in the model's half_sitting keyframe with v = 0")
      .def_property_readonly("time", &sim::Simulator::time)
      .def_property_readonly(
          "q", [](const sim::Simulator& s) { return Eigen::VectorXd(s.q()); }, "a copy")
      .def_property_readonly(
          "v", [](const sim::Simulator& s) { return Eigen::VectorXd(s.v()); }, "a copy")
      .def(
          "step",
          [](sim::Simulator& s, const std::optional<Eigen::VectorXd>& tau,
             const std::optional<Eigen::VectorXd>& qdd, std::pair<bool, bool> held) {
            const Eigen::VectorXd none;
            py::gil_scoped_release unlocked;
            s.step(tau ? *tau : none, qdd ? *qdd : none, sim::ContactSet{held.first, held.second});
          },
          py::arg("tau") = py::none(), py::arg("qdd") = py::none(),
          py::arg("held") = std::make_pair(true, true),
          "One control period: tau (physics) or qdd (ideal); held = (left, right) soles")
      .def(
          "apply_impulse",
          [](sim::Simulator& s, const std::string& site, const Eigen::Vector3d& impulse,
             std::pair<bool, bool> held) {
            s.apply_impulse(to_site(site), impulse, sim::ContactSet{held.first, held.second});
          },
          py::arg("site"), py::arg("impulse"), py::arg("held") = std::make_pair(true, true),
          "A push (N*s, world frame) at a site (paper eq. 23-24)")
      .def("reset", &sim::Simulator::reset, py::arg("q"), py::arg("v"), py::arg("time") = 0.0)
      .def_property_readonly("fell", [](const sim::Simulator& s) { return s.fall().fell; })
      .def_property_readonly("fall_reason", [](const sim::Simulator& s) { return s.fall().reason; })
      .def_property_readonly("com", &sim::Simulator::com)
      .def_property_readonly("total_linear_momentum", &sim::Simulator::total_linear_momentum)
      .def(
          "site_position",
          [](const sim::Simulator& s, const std::string& site) {
            return s.site_position(to_site(site));
          },
          py::arg("site"));

  py::class_<experiment::ClosedLoop>(
      m, "ClosedLoop",
      "A scenario in closed loop, one control tick per step() (experiment::ClosedLoop)")
      .def(py::init([](const scenario::Scenario& scenario, const std::optional<std::string>& mode,
                       const std::optional<std::filesystem::path>& out_dir, bool keep_samples) {
             experiment::RunOptions options;
             if (mode)
               options.simulation = scenario::parse_simulation_mode(*mode);
             options.out_dir = out_dir.value_or(std::filesystem::path());
             options.keep_samples = keep_samples;
             return std::make_unique<experiment::ClosedLoop>(scenario, options);
           }),
           py::arg("scenario"), py::arg("simulation") = py::none(), py::arg("out_dir") = py::none(),
           py::arg("keep_samples") = true)
      .def(
          "step",
          [](experiment::ClosedLoop& loop, int ticks) {
            py::gil_scoped_release unlocked;
            for (int i = 0; i < ticks; ++i)
              loop.step();
          },
          py::arg("ticks") = 1, "Runs `ticks` control ticks (also past the end if asked)")
      .def("done", &experiment::ClosedLoop::done, "duration reached or the robot fell")
      .def("reset", &experiment::ClosedLoop::reset)
      .def(
          "push",
          [](experiment::ClosedLoop& loop, const Eigen::Vector3d& impulse,
             const std::string& site) { loop.push(impulse, to_site(site)); },
          py::arg("impulse"), py::arg("site") = "torso", "A push now (N*s, world frame)")
      .def("set_hand_target", &experiment::ClosedLoop::set_hand_target, py::arg("position"),
           "Replaces the scenario's waypoints from now on")
      .def_property_readonly("hand_target", &experiment::ClosedLoop::hand_target)
      .def_property_readonly("time", &experiment::ClosedLoop::time)
      .def_property_readonly("control_period", &experiment::ClosedLoop::control_period)
      .def_property_readonly("ticks_done", &experiment::ClosedLoop::ticks_done)
      .def_property_readonly("num_ticks", &experiment::ClosedLoop::num_ticks)
      .def_property_readonly(
          "q",
          [](const experiment::ClosedLoop& loop) { return Eigen::VectorXd(loop.simulator().q()); },
          "the simulated robot's configuration (a copy)")
      .def_property_readonly(
          "v",
          [](const experiment::ClosedLoop& loop) { return Eigen::VectorXd(loop.simulator().v()); },
          "the simulated robot's velocity (a copy)")
      .def_property_readonly(
          "fell", [](const experiment::ClosedLoop& loop) { return loop.simulator().fall().fell; })
      .def_property_readonly(
          "tau",
          [](const experiment::ClosedLoop& loop) {
            return Eigen::VectorXd(loop.controller().tau());
          },
          "the last tick's joint torques (a copy)")
      .def_property_readonly(
          "report",
          [](const experiment::ClosedLoop& loop) -> py::object {
            if (!loop.has_ticked())
              return py::none();
            return report_dict(loop.report());
          },
          "the last tick's controller report (a dict), None before the first tick")
      .def_property_readonly(
          "samples",
          [](const experiment::ClosedLoop& loop) { return tick_columns(loop.samples()); },
          "the per-tick columns so far (as Run.log)")
      .def(
          "summary",
          [](const experiment::ClosedLoop& loop) { return summary_object(loop.summary()); },
          "summary.json's content for the ticks so far")
      .def(
          "_finish", [](experiment::ClosedLoop& loop) { return run_tuple(loop.finish()); },
          "Ends the run (flushes log.csv, writes summary.json with out_dir): "
          "(summary, log, summary_path, log_path)");
}

}  // namespace poise::python
