#include "walking_loop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "poise/hls/solver.hpp"

namespace poise::walk::testing {
namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Convex hull (Andrew's monotone chain), counter-clockwise.
std::vector<Eigen::Vector2d> hull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Eigen::Vector2d> h(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(h[k - 1] - h[k - 2], points[i] - h[k - 2]) <= 0)
      --k;
    h[k++] = points[i];
  }
  for (size_t i = points.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 1] - h[k - 2], points[i - 1] - h[k - 2]) <= 0)
      --k;
    h[k++] = points[i - 1];
  }
  h.resize(k - 1);
  return h;
}

}  // namespace

double distance_outside(const Eigen::Vector2d& p, const std::vector<Footstep>& feet,
                        const Eigen::Vector2d& half_size) {
  std::vector<Eigen::Vector2d> corners;
  for (const Footstep& foot : feet) {
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        corners.push_back(foot.p_world + foot.R_world_foot() * Eigen::Vector2d(sx * half_size.x(),
                                                                               sy * half_size.y()));
      }
    }
  }
  const std::vector<Eigen::Vector2d> h = hull(corners);
  double outside = 0.0;  // the largest violated half-plane distance
  for (size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d edge = h[(i + 1) % h.size()] - h[i];
    outside = std::max(outside, -cross(edge, p - h[i]) / edge.norm());
  }
  return outside;
}

WalkingResult run_walking(const WalkingOptions& options) {
  GaitConfig gait = options.gait;
  gait.adaptive = gait.adaptive || options.adaptive;
  Preview preview(options.preview, GaitTimeline(gait));
  StepTimer timer(options.timing);
  const GaitTimeline& timeline = preview.timeline();  // re-timed by the timer
  const int nw = preview.num_variables();
  const int n = preview.intervals();
  const double ratio = options.preview.interval / options.dt;
  if (std::abs(ratio - std::round(ratio)) > 1e-9) {
    throw std::invalid_argument("WalkingOptions.dt must divide PreviewConfig.interval");
  }

  // Levels: simple bounds (ẑ, Δp̂ rectangles; c̈₀ pinned to the model's state) > capturability >
  // weighted objectives (CoP centring, CoP velocity, CoM velocity reference, swing jerk).
  hls::Problem problem;
  problem.num_variables = nw;
  problem.levels.resize(3);
  problem.levels[0].resize(0, nw, nw);
  problem.levels[1].resize(2, nw);
  const int objective_rows = 2 * n + 2 * n + 2 * n + 2;
  problem.levels[2].resize(objective_rows, nw);
  hls::Solver solver;
  solver.reserve(problem);

  Footholds feet;
  WalkingResult result;
  result.footholds = {feet.left, feet.right};
  Eigen::Vector3d x_axis[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};  // (c, ċ, c̈)
  SwingState swing;
  swing.ground_height = options.swing_ground_height;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(nw);
  bool have_solution = false;
  Phase previous_phase = timeline.at(0.0);
  Footstep planned_landing;
  const double w2 = preview.omega() * preview.omega();
  const long ticks = std::lround(options.duration / options.dt);

  for (long tick = 0; tick <= ticks; ++tick) {
    const double t = tick * options.dt;
    const Phase phase = timeline.at(t);
    // Contact events of the kinematic feet.
    if (previous_phase.kind == Phase::Kind::kSingle && phase.kind != Phase::Kind::kSingle) {
      // The foot is put down on its planned footstep; how far the swing trajectory itself ended
      // from it is recorded separately.
      Footstep& landed = feet.of(previous_phase.swing);
      landed = planned_landing;
      result.landings.push_back(t);
      result.footholds.push_back(landed);
      result.landing_errors.push_back(
          (swing.position_world.head<2>() - planned_landing.p_world).norm());
    }
    if (phase.kind == Phase::Kind::kSingle && previous_phase.kind != Phase::Kind::kSingle) {
      const Footstep& lifting = feet.of(phase.swing);
      swing.position_world << lifting.p_world, options.swing_ground_height;
      swing.velocity_world.setZero();
    }
    previous_phase = phase;
    if (options.push_time >= 0.0 && std::abs(t - options.push_time) < 0.5 * options.dt) {
      x_axis[0][1] += options.push.x();
      x_axis[1][1] += options.push.y();
    }

    const Eigen::Vector2d com(x_axis[0][0], x_axis[1][0]);
    const Eigen::Vector2d com_velocity(x_axis[0][1], x_axis[1][1]);
    preview.update(t, com, com_velocity, feet, &swing);
    double timing_margin = 0.0;
    if (options.adaptive) {
      StepTimingInputs in;
      in.walk = options.velocity_reference(t).norm() > 1e-3;
      in.acc_lower = in.acc_upper = Eigen::Vector2d(x_axis[0][2], x_axis[1][2]);  // pinned
      if (phase.kind == Phase::Kind::kSingle && planned_landing.foot == phase.swing) {
        in.swing = &swing;
        in.swing_target = planned_landing.p_world;
      }
      const StepTimingDecision& decision = timer.choose(t, preview, in);
      timing_margin = decision.margin;
      if (options.on_timing)
        options.on_timing(t, timer);
      if (decision.changed) {
        // Re-timed events lie in the future: the phase now is unchanged.
        preview.update(t, com, com_velocity, feet, &swing);
      }
    }
    if (phase.kind == Phase::Kind::kSingle &&
        (result.lift_offs.empty() || result.lift_offs.back() < phase.t_start - 1e-9)) {
      result.lift_offs.push_back(phase.t_start);
    }

    hls::Level& bounds = problem.levels[0];
    for (int i = 0; i < nw; ++i) {
      bounds.bounds.index[i] = i;
      bounds.bounds.lower[i] = preview.lower()[i];
      bounds.bounds.upper[i] = preview.upper()[i];
    }
    for (int axis = 0; axis < 2; ++axis) {  // third-order model: c̈ is part of the state
      bounds.bounds.lower[preview.com_acc_index() + axis] = x_axis[axis][2];
      bounds.bounds.upper[preview.com_acc_index() + axis] = x_axis[axis][2];
    }
    hls::Level& capture = problem.levels[1];
    capture.A = preview.capturability().A;
    capture.lower = -preview.capturability().b;
    capture.upper = capture.lower;

    hls::Level& objectives = problem.levels[2];
    int row = 0;
    auto add_rows = [&](const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double gain) {
      objectives.A.middleRows(row, A.rows()) = gain * A;
      objectives.lower.segment(row, A.rows()) = -gain * b;
      objectives.upper.segment(row, A.rows()) = -gain * b;
      row += static_cast<int>(A.rows());
    };
    add_rows(preview.cop_centering().A, preview.cop_centering().b, options.centering_gain);
    add_rows(preview.cop_velocity_rows().A, preview.cop_velocity_rows().b,
             options.cop_velocity_gain);
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d v_ref = options.velocity_reference(preview.interval_end_time(k));
      for (int axis = 0; axis < 2; ++axis) {
        const int state = Preview::state_row(k, axis, 1);
        objectives.A.row(row) = options.com_velocity_gain * preview.com_states().A.row(state);
        objectives.lower[row] =
            options.com_velocity_gain * (v_ref[axis] - preview.com_states().b[state]);
        objectives.upper[row] = objectives.lower[row];
        ++row;
      }
    }
    add_rows(preview.swing_jerk().A.topRows(2), preview.swing_jerk().b.head(2),
             options.swing_jerk_gain);

    if (have_solution) {
      preview.shift_guess(w);
      hls::WarmStart guess;
      guess.x = &w;
      solver.solve(problem, guess);
    } else {
      solver.solve(problem);
    }
    const hls::Solution& solution = solver.solution();
    w = solution.x;
    have_solution = true;

    WalkingSample sample;
    sample.t = t;
    sample.com = com;
    sample.com_velocity = com_velocity;
    sample.phase = phase;
    sample.swing = swing.position_world;
    sample.solved = solution.status == hls::Status::kOptimal;
    sample.iterations = solution.iterations;
    sample.timing_margin = timing_margin;
    sample.capture_violation = preview.capturability().value(w).norm();
    for (int axis = 0; axis < 2; ++axis) {
      sample.cop[axis] = x_axis[axis][0] - x_axis[axis][2] / w2;
    }
    std::vector<Footstep> support;
    if (phase.kind == Phase::Kind::kSingle) {
      support = {feet.of(phase.support)};
    } else {
      support = {feet.left, feet.right};
    }
    sample.cop_outside = distance_outside(sample.cop, support, options.preview.cop_half_size);
    result.max_cop_outside = std::max(result.max_cop_outside, sample.cop_outside);
    result.failed_solves += sample.solved ? 0 : 1;
    result.samples.push_back(sample);

    // Exact integration over one tick with the first interval's CoP rate (dt <= T0 always).
    const IntervalModel tick_model = discretize(preview.omega(), options.dt);
    const Eigen::VectorXd cop_rate = preview.cop_velocities().value(w);
    for (int axis = 0; axis < 2; ++axis) {
      x_axis[axis] = tick_model.A_zoh * x_axis[axis] + tick_model.B_zoh * cop_rate[axis];
    }
    if (preview.swing_active()) {
      planned_landing = preview.footstep(0, w);
      const Eigen::Vector3d acc = preview.swing_acceleration().value(w);
      swing.position_world +=
          options.dt * swing.velocity_world + 0.5 * options.dt * options.dt * acc;
      swing.velocity_world += options.dt * acc;
    }
  }
  return result;
}

}  // namespace poise::walk::testing
