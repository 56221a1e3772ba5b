// walk_velocity: walking by command, without a target. The preview's CoM velocity at the end of
// every interval k follows the commanded velocity turned with the heading,
//   ċ_k = R(ψ + ω (t_k − t)) v,
// with v in the heading frame (x forward, y to the left), ψ the feet's heading now and ω the
// commanded yaw rate (2N rows on the preview block). The command also turns the footsteps at ω
// (ControllerConfig::turning) and, with the adaptive gait, makes the robot step while it is
// non-zero; a zero command (a timeline's, or one set at run time) asks the CoM to stop, so the
// robot comes to stand. The command is a constant, a timeline of commands, or set at run time
// (Controller::set_velocity_command). With approach_speed, a reaching target too far to reach
// (TickInputs::walk_target) replaces the command: the robot walks towards it, facing it, and the
// reaching task does the rest, and once that task's point is on the target the robot stops (a zero
// command). With neither (a zero constant, no timeline entry in force, nothing
// set) the task is idle: its rows are inert.
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "poise/wbc/registry.hpp"

namespace poise::wbc::tasks {
namespace {

constexpr double kStillSpeed = 1e-3;  // m/s: an approach slower than this is no command

struct TimedCommand {
  double t = 0.0;  // s, from this time of the controller's clock on
  VelocityCommand command;
};

struct Params {
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  // m/s, heading frame
  double yaw_rate = 0.0;                               // rad/s
  std::vector<TimedCommand> timeline;                  // replaces the constant from its first t
  double approach_speed = 0.0;                         // m/s towards TickInputs::walk_target
  double slow_down = 1.0;                              // m: full speed beyond this distance
  double recovery_scale = 1.0;                         // row factor while no plan is capturable
};

Eigen::Vector2d read_vector2(const TaskParams& v, const std::string& field) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    throw TaskError("", field, "expected [forward, left] in m/s, got " + describe(v));
  }
  const Eigen::Vector2d out(v[0].get<double>(), v[1].get<double>());
  if (!out.allFinite())
    throw TaskError("", field, "expected finite velocities in m/s, got " + describe(v));
  return out;
}

void read_timeline(const TaskParams& v, Params& p, const std::string& field) {
  p.timeline.clear();
  if (v.is_null())
    return;
  if (!v.is_array()) {
    throw TaskError(
        "", field,
        "expected a list of {t, velocity: [forward, left], yaw_rate}, got " + describe(v));
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string item = field + "[" + std::to_string(i) + "]";
    const TaskParams& e = v[i];
    if (!e.is_object() || !e.contains("t")) {
      throw TaskError("", item,
                      "expected {t, velocity: [forward, left], yaw_rate}, got " + describe(e));
    }
    for (auto it = e.begin(); it != e.end(); ++it) {
      if (it.key() != "t" && it.key() != "velocity" && it.key() != "yaw_rate") {
        throw TaskError("", item + "." + it.key(),
                        "unknown key; expected t, velocity and yaw_rate");
      }
    }
    TimedCommand c;
    c.t = read_number(e["t"], item + ".t", Range::kNonNegative);
    if (e.contains("velocity"))
      c.command.velocity = read_vector2(e["velocity"], item + ".velocity");
    if (e.contains("yaw_rate"))
      c.command.yaw_rate = read_number(e["yaw_rate"], item + ".yaw_rate", Range::kAny);
    if (!p.timeline.empty() && !(c.t > p.timeline.back().t)) {
      throw TaskError("", item + ".t",
                      "expected times in increasing order, got " + std::to_string(c.t) +
                          " s after " + std::to_string(p.timeline.back().t) + " s");
    }
    p.timeline.push_back(c);
  }
}

TaskParams write_timeline(const Params& p) {
  if (p.timeline.empty())
    return nullptr;
  TaskParams out = TaskParams::array();
  for (const TimedCommand& c : p.timeline) {
    out.push_back({{"t", c.t},
                   {"velocity", {c.command.velocity.x(), c.command.velocity.y()}},
                   {"yaw_rate", c.command.yaw_rate}});
  }
  return out;
}

class WalkVelocity final : public Task {
 public:
  WalkVelocity(const Params& p, const TaskContext&)
      : timeline_(p.timeline),
        approach_speed_(p.approach_speed),
        slow_down_(p.slow_down),
        recovery_scale_(p.recovery_scale) {
    constant_.velocity = p.velocity;
    constant_.yaw_rate = p.yaw_rate;
  }

  int rows(const VariableLayout&, const walk::Preview& p) const override {
    return 2 * p.intervals();
  }

  void reset(const TickInputs&) override { override_.reset(); }

  const VelocityCommand* velocity_command(const TickInputs& in) const override {
    if (approach_speed_ > 0.0 && in.walk_target.allFinite() && !in.walk_target.isZero(0.0)) {
      // Towards the far target at approach_speed, slower within slow_down and while the robot
      // does not face it yet (none beyond 90 degrees: it turns first), in the heading frame.
      const Eigen::Vector2d& d = in.walk_target;
      const Eigen::Vector2d u = d.normalized();
      const double c = std::cos(in.heading), s = std::sin(in.heading);
      const double facing = std::max(0.0, c * u.x() + s * u.y());
      const double speed = approach_speed_ * facing * std::min(1.0, d.norm() / slow_down_);
      // Turning on the spot (the target beside or behind): idle, not a zero command, which would
      // hold the CoM still against the weight shift every lift-off needs, so that no step came.
      if (speed < kStillSpeed)
        return nullptr;
      const Eigen::Vector2d v = speed * u;
      approach_.velocity = Eigen::Vector2d(c * v.x() + s * v.y(), -s * v.x() + c * v.y());
      approach_.yaw_rate = 0.0;
      return &approach_;
    }
    // At the target the approach brought a point to: stop there (see TickInputs::walk_arrived).
    if (approach_speed_ > 0.0 && in.walk_arrived)
      return &stop_;
    if (override_)
      return &*override_;
    const VelocityCommand* command = constant_.moving() ? &constant_ : nullptr;
    for (const TimedCommand& c : timeline_) {
      if (in.t + walk::kTimeEpsilon >= c.t)
        command = &c.command;
    }
    return command;  // nullptr: idle (no target to approach, nothing commanded)
  }

  bool set_velocity_command(const VelocityCommand& command) override {
    override_ = command;
    return true;
  }

  void fill(const TickInputs& in, Rows rows) const override {
    const walk::Preview& p = *in.preview;
    const VelocityCommand* commanded = velocity_command(in);
    const double scale = recovery_factor(in, recovery_scale_);
    // Idle, or free during a recovery: the rows stay inert (the controller hands them over so),
    // so that a reaching task's last steps are not held back.
    if (commanded == nullptr || scale == 0.0)
      return;
    const VelocityCommand& command = *commanded;
    const walk::AffineRows& states = p.com_states();
    const Block& pb = in.layout->preview;
    for (int k = 0; k < p.intervals(); ++k) {
      const double yaw = in.heading + command.yaw_rate * (p.interval_end_time(k) - p.time());
      const double c = std::cos(yaw), s = std::sin(yaw);
      const Eigen::Vector2d v(c * command.velocity.x() - s * command.velocity.y(),
                              s * command.velocity.x() + c * command.velocity.y());
      for (int axis = 0; axis < 2; ++axis) {
        const int row = walk::Preview::state_row(k, axis, 1);
        const int i = 2 * k + axis;
        rows.A.row(i).segment(pb.offset, pb.size) = states.A.row(row);
        rows.equal(i, v[axis] - states.b[row]);
      }
    }
    if (scale != 1.0)
      rows.scale(scale);
  }

  bool has_status() const override { return true; }
  TaskStatus status(const TickInputs& in) const override {
    TaskStatus s;
    static const VelocityCommand kStill;
    const VelocityCommand* commanded = velocity_command(in);
    const VelocityCommand& command = commanded != nullptr ? *commanded : kStill;
    s.active = command.moving();
    // The CoM velocity now against the command, in the heading frame.
    const Eigen::Vector2d v = in.robot->com_velocity().head<2>();
    const double c = std::cos(in.heading), sn = std::sin(in.heading);
    const Eigen::Vector2d local(c * v.x() + sn * v.y(), -sn * v.x() + c * v.y());
    s.error = (local - command.velocity).norm();
    return s;
  }

 private:
  VelocityCommand constant_;
  std::vector<TimedCommand> timeline_;
  std::optional<VelocityCommand> override_;
  double approach_speed_, slow_down_, recovery_scale_;
  mutable VelocityCommand approach_;  // this tick's command towards the walk target
  const VelocityCommand stop_;        // zero: the CoM stands still
};

}  // namespace

void register_walk_velocity(TaskRegistry& registry) {
  registry.add(task_type<WalkVelocity>(
      "walk_velocity",
      "walking by command: the preview's CoM velocity follows a velocity in the heading frame "
      "turning at a yaw rate",
      // Weight 100 on level 4, as much as the preview's CoP centring (per m/s against per m): at
      // 10 the robot walked at 0.35 m/s when asked for 0.5; at 300 the CoM ran ahead of the
      // turning feet (0.24 m/s forward in their frame when asked 0.3 m/s at 0.3 rad/s).
      4.0, 100.0,
      ParamSet<Params>()
          .custom(
              "velocity", "[forward, left]",
              [](const TaskParams& v, Params& p, const std::string& f) {
                p.velocity = read_vector2(v, f);
              },
              [](const Params& p) -> TaskParams {
                return {p.velocity.x(), p.velocity.y()};
              },
              "commanded CoM velocity in the heading frame, m/s")
          .number("yaw_rate", &Params::yaw_rate, Range::kAny, "commanded yaw rate, rad/s")
          .custom("timeline", "[{t, velocity, yaw_rate}, ...]", read_timeline, write_timeline,
                  "commands in force from their time t (s) on, replacing velocity and yaw_rate; "
                  "set_velocity_command replaces either at run time")
          .number("approach_speed", &Params::approach_speed, Range::kNonNegative,
                  "speed towards a reaching target too far to reach (ControllerConfig::turning "
                  "on), in place of the command while there is one, m/s (0: off)")
          .number("slow_down", &Params::slow_down, Range::kPositive,
                  "distance from the target's chain within which the approach slows down "
                  "linearly, m")
          .number("recovery_scale", &Params::recovery_scale, Range::kNonNegative,
                  "factor on the rows while the step timer finds no capturable plan (adaptive "
                  "gait; 0: no walking command during a recovery; 1: always the same task)")));
}

}  // namespace poise::wbc::tasks
