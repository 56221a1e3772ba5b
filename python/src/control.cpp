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
#include "poise/wbc/controller.hpp"

namespace py = pybind11;

namespace poise::python {

namespace {

// JSON (task parameters, descriptions) <-> Python objects, through the json module.
py::object to_python(const nlohmann::json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

nlohmann::json to_json(const py::handle& value) {
  return nlohmann::json::parse(
      py::module_::import("json").attr("dumps")(value).cast<std::string>());
}

// A task's parameters from Python: a dict (JSON-compatible values).
wbc::TaskParams task_params(const py::object& params, const std::string& task) {
  if (params.is_none())
    return wbc::TaskParams::object();
  if (!py::isinstance<py::dict>(params))
    throw py::value_error("task '" + task + "': params: expected a dict, got " +
                          py::str(params.get_type().attr("__name__")).cast<std::string>());
  return to_json(params);
}

py::dict task_dict(const wbc::TaskSpec& spec) {
  py::dict out;
  out["name"] = spec.name;
  out["type"] = spec.type;
  out["enabled"] = spec.enabled;
  out["level"] = spec.level;
  out["weight"] = spec.weight;
  out["params"] = to_python(spec.params);
  return out;
}

robot::Model model_from(const py::object& model) {
  if (model.is_none())
    return robot::Model::load(robot::default_model_path().string());
  if (py::isinstance<robot::Model>(model))
    return model.cast<robot::Model>();
  return robot::Model::load(py::str(model).cast<std::string>());
}

int task_index(const wbc::Controller& controller, const std::string& name) {
  const int i = controller.find_task(name);
  if (i < 0) {
    std::string names;
    for (int k = 0; k < controller.num_tasks(); ++k)
      names += (k ? ", " : "") + controller.task_info(k).name;
    throw py::value_error("no enabled task named '" + name + "' (tasks: " + names + ")");
  }
  return i;
}

// "torso", "right_hand", ... (the scenario spelling; errors list the valid ones).
robot::Site to_site(const std::string& name) {
  return experiment::to_robot_site(scenario::parse_site_name(name));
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
  out["budget"] = report.budget;
  out["certified_levels"] = report.certified_levels;
  out["variables"] = report.variables;
  out["equalities"] = report.equalities;
  out["inequalities"] = report.inequalities;
  py::dict phase;
  phase["kind"] = phase_name(report.phase.kind);
  phase["support"] = walk::to_string(report.phase.support);
  phase["swing"] = walk::to_string(report.phase.swing);
  phase["step_index"] = report.phase.step_index;
  phase["t_start"] = report.phase.t_start;
  phase["t_end"] = report.phase.t_end;
  out["phase"] = phase;
  py::list steps;
  for (const walk::Footstep& step : report.planned_footsteps) {
    py::dict s;
    s["foot"] = walk::to_string(step.foot);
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
  out["walk_demand"] = report.walk_demand;
  py::dict heading;
  heading["active"] = report.heading_target.active;
  heading["yaw"] = report.heading_target.yaw;
  heading["yaw_rate"] = report.heading_target.yaw_rate;
  out["heading_target"] = heading;  // what the footsteps turn towards (docs/wbc.md "Turning")
  out["heading"] = report.heading;  // the feet's mean yaw now, rad
  return out;
}

void bind_control(py::module_& m) {
  py::class_<robot::Model>(m, "Model", "A humanoid model (MJCF) with the sites Poise needs")
      .def_static(
          "load",
          [](const std::optional<std::filesystem::path>& path) {
            return robot::Model::load(path.value_or(robot::default_model_path()).string());
          },
          py::arg("path") = py::none(),
          "Loads a robot description (robot.yaml) or a model file (MJCF/URDF; default: the "
          "HRP-2-like robot)")
      .def_property_readonly("name", [](const robot::Model& m) { return m.description().name; })
      .def_property_readonly(
          "description_file", [](const robot::Model& m) { return m.description().file.string(); },
          "the robot.yaml it was loaded with ('' for a bare model file)")
      .def_property_readonly("standing_keyframe", &robot::Model::standing_keyframe)
      .def_property_readonly("sole_half_size", &robot::Model::sole_half_size)
      .def_property_readonly(
          "walking",
          [](const robot::Model& m) {
            const robot::Walking& w = m.walking();
            py::dict out;
            out["stance_width"] = w.stance_width;
            out["step_length_range"] = w.step_length_range;
            out["step_width_range"] = w.step_width_range;
            out["recovery_step_length_range"] = w.recovery_step_length_range;
            out["recovery_step_width_range"] = w.recovery_step_width_range;
            out["step_height"] = w.step_height;
            out["com_height"] = w.com_height;
            out["step_duration"] = w.step_duration;
            out["double_support"] = w.double_support;
            out["cop_half_size"] = w.cop_half_size;
            out["leg_length"] = w.leg_length;
            out["derived"] = w.derived;
            return out;
          },
          "the walking geometry as resolved (robot::Walking; `derived` names what came from "
          "the model)")
      .def(
          "joint_group",
          [](const robot::Model& m, const std::string& group) {
            std::vector<std::string> names;
            for (int i : m.joint_group(group))
              names.push_back(m.actuated_joint_names()[i]);
            return names;
          },
          py::arg("group"), "the actuated joints of legs, arms, torso or neck")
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

  py::class_<wbc::ControllerConfig>(
      m, "ControllerConfig",
      "The controller's configuration: the hierarchy as data (tasks with type, level, weight, "
      "parameters; docs/wbc.md), solver options, ...")
      .def(py::init<>(),
           "The default controller (adaptive gait, turning, Hierarchy::standard(); docs/wbc.md)")
      .def(py::init<const robot::Model&>(), py::arg("model"),
           "The default controller for a robot: its walking geometry and standing keyframe")
      .def_static("paper", py::overload_cast<>(&wbc::ControllerConfig::paper),
                  "The paper's controller: fixed gait, no turning, Hierarchy::paper()")
      .def_static("paper", py::overload_cast<const robot::Model&>(&wbc::ControllerConfig::paper),
                  py::arg("model"), "The paper's controller for a robot")
      .def_static(
          "from_scenario",
          [](const scenario::Scenario& s) { return experiment::controller_config(s); },
          py::arg("scenario"), "What a scenario's controller: section and hand_target ask for")
      .def_property_readonly(
          "tasks",
          [](const wbc::ControllerConfig& c) {
            py::list out;
            for (const wbc::TaskSpec& spec : c.hierarchy.tasks())
              out.append(task_dict(spec));
            return out;
          },
          "[{name, type, enabled, level, weight, params}] in hierarchy order (a copy)")
      .def(
          "add_task",
          [](wbc::ControllerConfig& c, std::string name, std::string type, const py::object& params,
             std::optional<double> level, std::optional<double> weight) {
            wbc::TaskParams p = task_params(params, name);
            c.hierarchy.add(std::move(name), std::move(type), std::move(p), level, weight);
          },
          py::arg("name"), py::arg("type"), py::arg("params") = py::none(), py::kw_only(),
          py::arg("level") = py::none(), py::arg("weight") = py::none(),
          "A task of a registered type (`poise tasks` lists them); level/weight default to the "
          "type's placement")
      .def(
          "set_task",
          [](wbc::ControllerConfig& c, const std::string& name, std::optional<bool> enabled,
             std::optional<double> level, std::optional<double> weight, const py::object& params) {
            wbc::TaskSpec& spec = c.hierarchy.at(name);
            if (enabled)
              spec.enabled = *enabled;
            if (level)
              spec.level = *level;
            if (weight)
              spec.weight = *weight;
            if (!params.is_none())
              spec.params.update(task_params(params, name));
          },
          py::arg("name"), py::kw_only(), py::arg("enabled") = py::none(),
          py::arg("level") = py::none(), py::arg("weight") = py::none(),
          py::arg("params") = py::none(),
          "Changes a task; params: the keys given replace the task's ones")
      .def(
          "remove_task",
          [](wbc::ControllerConfig& c, const std::string& name) {
            return c.hierarchy.remove(name);
          },
          py::arg("name"))
      .def_readwrite("solver", &wbc::ControllerConfig::solver, "hls.Options of the per-tick solve")
      .def_readwrite("com_height_from_state", &wbc::ControllerConfig::com_height_from_state)
      .def_readwrite("last_level_damping", &wbc::ControllerConfig::last_level_damping)
      .def("validate", &wbc::ControllerConfig::validate);

  py::class_<wbc::Controller>(m, "Controller",
                              "The whole-body controller: one hierarchy solve per tick() "
                              "(docs/wbc.md)")
      .def(
          py::init([](const py::object& model, const std::optional<wbc::ControllerConfig>& config) {
            const robot::Model m = model_from(model);
            return std::make_unique<wbc::Controller>(m, config.value_or(wbc::ControllerConfig(m)));
          }),
          py::arg("model") = py::none(), py::arg("config") = py::none(),
          "model: a Model, a path or None (the HRP-2-like model); config: a ControllerConfig "
          "(default: ControllerConfig(model), the default controller with the robot's walking "
          "geometry)")
      .def("reset", &wbc::Controller::reset, py::arg("t"), py::arg("q"), py::arg("v"),
           "Starts a run at time t from the state (q, v)")
      .def(
          "tick",
          [](wbc::Controller& c, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
            {
              py::gil_scoped_release unlocked;
              c.tick(t, q, v);
            }
            return py::make_tuple(Eigen::VectorXd(c.tau()), report_dict(c.report()));
          },
          py::arg("t"), py::arg("q"), py::arg("v"),
          "One control tick: (tau, report); also sets qdd and contacts for the simulator")
      .def_property_readonly(
          "tau", [](const wbc::Controller& c) { return Eigen::VectorXd(c.tau()); }, "a copy")
      .def_property_readonly(
          "qdd", [](const wbc::Controller& c) { return Eigen::VectorXd(c.qdd()); }, "a copy")
      .def_property_readonly(
          "contacts",
          [](const wbc::Controller& c) {
            return std::make_pair(c.contacts().left, c.contacts().right);
          },
          "(left, right): the soles held this tick (Simulator.step's held)")
      .def_property_readonly("report",
                             [](const wbc::Controller& c) { return report_dict(c.report()); })
      .def(
          "set_target",
          [](wbc::Controller& c, const std::string& task, const Eigen::Vector3d& p) {
            task_index(c, task);
            return c.set_target(task, p);
          },
          py::arg("task"), py::arg("position"),
          "Replaces a task's point reference from now on; False if it has none")
      .def(
          "task_status",
          [](const wbc::Controller& c, const std::string& task) {
            const wbc::TaskStatus status = c.task_status(task_index(c, task));
            py::dict out;
            out["active"] = status.active;
            out["error"] = status.error;
            out["violation"] = status.violation;
            out["waypoint"] = status.waypoint;
            out["target"] = Eigen::Vector3d(status.target);
            return out;
          },
          py::arg("task"), "How a task is met at the last tick's state")
      .def_property_readonly(
          "tasks",
          [](const wbc::Controller& c) {
            std::vector<std::string> names;
            for (int i = 0; i < c.num_tasks(); ++i)
              names.push_back(c.task_info(i).name);
            return names;
          },
          "the enabled tasks, in hierarchy order")
      .def_property_readonly(
          "hierarchy",
          [](const wbc::Controller& c) { return to_python(c.hierarchy_description()); },
          "the hierarchy as solved (levels, tasks, rows), as in summary.json")
      .def_property_readonly(
          "problem", [](const wbc::Controller& c) { return hls::Problem(c.problem()); },
          "a copy of the last tick's hls.Problem")
      .def_property_readonly(
          "solution", [](const wbc::Controller& c) { return hls::Solution(c.solution()); },
          "a copy of the last tick's hls.Solution");

  py::class_<sim::Simulator>(m, "Simulator",
                             "The simulated robot: MuJoCo physics with torques, or the ideal "
                             "integration of the controller's accelerations (docs/sim.md)")
      .def(py::init([](const robot::Model& model, const std::string& simulation,
                       double control_period) {
             sim::SimConfig config = sim::sim_config_for(model);
             config.mode =
                 scenario::parse_simulation_mode(simulation) == scenario::SimulationMode::kPhysics
                     ? sim::Mode::kPhysics
                     : sim::Mode::kIdeal;
             config.control_period = control_period;
             return std::make_unique<sim::Simulator>(model, config);
           }),
           py::arg("model"), py::arg("simulation") = "physics",
           py::arg("control_period") = sim::SimConfig{}.control_period,
           "Starts in the robot's standing keyframe with v = 0")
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
            s.step(tau ? *tau : none, qdd ? *qdd : none,
                   robot::SoleContacts{held.first, held.second});
          },
          py::arg("tau") = py::none(), py::arg("qdd") = py::none(),
          py::arg("held") = std::make_pair(true, true),
          "One control period: tau (physics) or qdd (ideal); held = (left, right) soles")
      .def(
          "apply_impulse",
          [](sim::Simulator& s, const std::string& site, const Eigen::Vector3d& impulse,
             std::pair<bool, bool> held) {
            s.apply_impulse(to_site(site), impulse, robot::SoleContacts{held.first, held.second});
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
      .def(
          "set_velocity_command",
          [](experiment::ClosedLoop& loop, const std::string& task, double forward, double left,
             double yaw_rate) {
            wbc::VelocityCommand command;
            command.velocity = Eigen::Vector2d(forward, left);
            command.yaw_rate = yaw_rate;
            return loop.set_velocity_command(task, command);
          },
          py::arg("task"), py::arg("forward") = 0.0, py::arg("left") = 0.0,
          py::arg("yaw_rate") = 0.0,
          "Replaces the command of the walk_velocity task `task` from now on (m/s in the heading "
          "frame, rad/s); False if there is no such task")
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
