// The task tests' bench (test_tasks.cpp, test_preview_tasks.cpp): a generic robot state, one
// task built through the registry as the controller builds it, its rows filled at that state,
// and finite differences of robot::Data's velocities to check them against.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>

#include <memory>
#include <random>
#include <string>

#include "poise/robot/data.hpp"
#include "poise/wbc/controller.hpp"
#include "poise/wbc/layout.hpp"
#include "poise/wbc/registry.hpp"
#include "poise/wbc/task.hpp"

namespace poise::wbc::task_bench {

inline const robot::Model& hrp2() {
  static const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  return model;
}

// q, v = a generic state: half-sitting plus small joint offsets, base velocities, joint rates.
struct State {
  Eigen::VectorXd q, v;
};

inline State generic_state(unsigned seed, double base_lift = 0.0) {
  const robot::Model& m = hrp2();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  s.q = m.keyframe("half_sitting");
  s.q[2] += base_lift;
  for (int i = 7; i < m.nq(); ++i)
    s.q[i] += 0.1 * u(rng);
  Eigen::Vector4d quat(1.0, 0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
  s.q.segment<4>(3) = quat.normalized();
  s.v = Eigen::VectorXd::Zero(m.nv());
  for (int i = 0; i < m.nv(); ++i)
    s.v[i] = 0.5 * u(rng);
  return s;
}

inline Eigen::VectorXd random_vector(int n, unsigned seed, double scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i)
    x[i] = u(rng);
  return x;
}

// Everything a unit needs, built the same way the controller does.
struct Bench {
  ControllerConfig config;
  walk::GaitTimeline timeline{config.gait};
  walk::Preview preview{config.preview, timeline};
  VariableLayout layout = VariableLayout::make(hrp2().nv(), preview.num_variables());
  robot::Data data{hrp2()};
  TickInputs in;
  walk::Footholds feet;

  explicit Bench(const State& s, double t = 0.5) {
    data.update(s.q, s.v);
    walk::SwingState swing;
    swing.position_world = data.frame(robot::Site::kLeftSole).p_world;
    swing.velocity_world = data.frame(robot::Site::kLeftSole).velocity.head<3>();
    preview.update(t, data.com().head<2>(), data.com_velocity().head<2>(), feet, &swing);
    in.robot = &data;
    in.preview = &preview;
    in.layout = &layout;
    in.footholds = &feet;
    in.contact = ContactGeometry::make(0.7, 0.03, Eigen::Vector2d(0.09, 0.05));
    in.resize(hrp2().nv());
    in.compute_contact_maps();
  }

  // A task of a registered type, as the controller builds it (defaults filled in), reset at the
  // bench's state.
  std::unique_ptr<Task> make(const std::string& type, const TaskParams& params = {}) {
    const TaskType& t = TaskRegistry::global().at(type);
    TaskContext context{&hrp2(), &data, &layout, &preview};
    std::unique_ptr<Task> task = t.make(t.complete(params), context);
    task->reset(in);
    return task;
  }
  // The paper's instance of a task (Hierarchy::paper()).
  std::unique_ptr<Task> paper(const std::string& name, const TaskParams& extra = {}) {
    const Hierarchy h = Hierarchy::paper();
    const TaskSpec& spec = h.at(name);
    TaskParams params = spec.params;
    if (extra.is_object())
      params.update(extra);
    return make(spec.type, params);
  }

  struct Filled {
    Eigen::MatrixXd A;
    Eigen::VectorXd lower, upper;
  };
  Filled fill(const Task& task) const {
    const int n = task.rows(layout, preview);
    Filled f{Eigen::MatrixXd::Zero(n, layout.num_variables),
             Eigen::VectorXd::Constant(n, -hls::kInfinity),
             Eigen::VectorXd::Constant(n, hls::kInfinity)};
    task.fill(in, Rows{f.A, f.lower, f.upper});
    return f;
  }
  Filled fill(const std::unique_ptr<Task>& task) const { return fill(*task); }
};

// Site or CoM acceleration along the trajectory q(t) = q ⊕ (t v + t²/2 q̈), v(t) = v + t q̈,
// by central differences of the velocities robot::Data reports.
template <class Velocity>
Eigen::VectorXd fd_acceleration(const State& s, const Eigen::VectorXd& qdd, Velocity velocity) {
  const robot::Model& m = hrp2();
  const double eps = 1e-6;
  robot::Data d(m);
  Eigen::VectorXd out;
  for (int sign : {1, -1}) {
    const double t = sign * eps;
    Eigen::VectorXd q = s.q;
    Eigen::VectorXd step = t * s.v + 0.5 * t * t * qdd;
    mj_integratePos(m.mj(), q.data(), step.data(), 1.0);
    d.update(q, s.v + t * qdd);
    const Eigen::VectorXd vel = velocity(d);
    out = out.size() == 0 ? Eigen::VectorXd(vel) : Eigen::VectorXd(out - vel);
  }
  return out / (2 * eps);
}

}  // namespace poise::wbc::task_bench
