#include "poise/walk/step_timing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace poise::walk {
namespace {

bool same_plan(const StepPlan& a, const StepPlan& b) {
  const auto same = [](double x, double y) {
    return (std::isinf(x) && std::isinf(y)) || std::abs(x - y) < kTimeEpsilon;
  };
  return same(a.next_event, b.next_event) && a.next_swing == b.next_swing &&
         same(a.single_support, b.single_support) && same(a.double_support, b.double_support);
}

// Cost of keeping a landing the swing foot cannot make: more than anything else costs.
constexpr double kUnreachableLanding = 1e6;

// A time within this fraction of an interval below a grid point is on it (sums of tick periods
// carry rounding).
constexpr double kGridTolerance = 1e-6;

// Grid index of the first grid point >= time.
long first_grid_point(double time, double interval) {
  return static_cast<long>(std::ceil(time / interval - kGridTolerance));
}

// An event planned "after now" is at least this much later than t, so that when t is on a grid
// point first_grid_point(t + kAfterNow) is the next one: more than kGridTolerance of an interval
// for intervals under 1 s (the preview's are 0.1 s).
constexpr double kAfterNow = 1e-6;  // s

}  // namespace

StepTimer::StepTimer(const StepTimingConfig& config) : config_(config) {
  const auto require = [](double value, const char* field, bool positive) {
    if (!std::isfinite(value) || value < 0.0 || (positive && value == 0.0)) {
      throw std::invalid_argument(std::string("StepTimingConfig.") + field + " = " +
                                  std::to_string(value) + ": expected a finite value " +
                                  (positive ? "> 0" : ">= 0"));
    }
  };
  require(config.required_margin.x(), "required_margin[0]", false);
  require(config.required_margin.y(), "required_margin[1]", false);
  require(config.switch_margin, "switch_margin", false);
  require(config.commit_time, "commit_time", false);
  require(config.stall_time, "stall_time", false);
  require(config.max_swing_acceleration, "max_swing_acceleration", true);
  require(config.start_delay, "start_delay", false);
  require(config.lift_off_window, "lift_off_window", true);
  require(config.unwanted_cost, "unwanted_cost", false);
  require(config.fast_cadence_cost, "fast_cadence_cost", false);
  require(config.deviation_cost, "deviation_cost", false);
  candidates_.reserve(256);
}

bool StepTimer::swing_feasible(double t, const Phase& phase, double landing,
                               const StepTimingInputs& in, const Preview& preview) const {
  if (in.swing == nullptr)
    return true;
  const PreviewConfig& pc = preview.config();
  // The cubics of Preview::compute_swing with this landing time (remaining times clamped the
  // same way): horizontally towards the planned landing, vertically towards the apex at
  // mid-swing, then the ground.
  const double l = std::max(landing - t, pc.swing_min_time);
  const SwingState& s = *in.swing;
  const double a_max = config_.max_swing_acceleration;
  for (int axis = 0; axis < 2; ++axis) {
    const SwingCubic cubic = SwingCubic::through(s.position_world[axis], s.velocity_world[axis],
                                                 in.swing_target[axis], l);
    if (std::abs(cubic.acceleration(0.0)) > a_max)
      return false;
  }
  const double mid = 0.5 * (phase.t_start + landing);
  const bool rising = t + kTimeEpsilon < mid;
  const double lz = std::max((rising ? mid : landing) - t, pc.swing_min_time);
  const double apex = preview.step_height(landing - phase.t_start);
  const SwingCubic vertical = SwingCubic::through(s.position_world.z(), s.velocity_world.z(),
                                                  s.ground_height + (rising ? apex : 0.0), lz);
  return std::abs(vertical.acceleration(0.0)) <= a_max;
}

void StepTimer::evaluate(double t, Preview& preview, const StepTimingInputs& in,
                         const StepPlan& plan, const StepPlan& current, bool walking_plan,
                         double extra_cost, const StepReach& reach) {
  scratch_ = preview.timeline();
  scratch_.replan(t, plan);
  const CaptureRange range =
      preview.capture_range(scratch_, in.acc_lower, in.acc_upper, in.heading, reach);
  Candidate c;
  c.plan = plan;
  c.reach = reach;
  c.axis_margin = range.dcm_margin();
  c.current = same_plan(plan, current) && reach == preview.reach();
  // The shortfall against the requirement, worst axis (>= 0: met). The current plan's imminent
  // lift-off needs only to stay capturable (commit_time).
  // A plan that walks after a stall of stall_time: only capturable.
  const bool stalled = walking_plan && stalled_;
  const double extra = c.current || stalled ? 0.0 : config_.switch_margin;
  const bool committed = c.current && postponements_ > 0 &&
                         preview.phase().kind != Phase::Kind::kSingle &&
                         plan.next_event - t <= config_.commit_time + kTimeEpsilon;
  const Eigen::Vector2d required =
      committed || stalled ? Eigen::Vector2d::Zero() : Eigen::Vector2d(config_.required_margin);
  c.margin = (c.axis_margin - required - Eigen::Vector2d::Constant(extra)).minCoeff();
  // Steps nobody asked for cost per step in the horizon; standing while asked to walk, once.
  c.cost = extra_cost + config_.recovery_cost * reach.extended();
  if (in.walk && !walking_plan)
    c.cost += config_.unwanted_cost;
  if (!in.walk)
    c.cost += config_.unwanted_cost * range.steps_in_horizon;
  candidates_.push_back(c);
}

// Every other plan, with the footstep bounds of `reach`; the current plan's timing with other
// bounds too.
void StepTimer::generate(const Round& r, const StepReach& reach) {
  if (!(reach == r.preview.reach()))
    evaluate(r.t, r.preview, r.in, r.current, r.current, r.current_walks, r.current_cost, reach);
  if (r.phase.kind == Phase::Kind::kSingle)
    generate_landings(r, reach);
  else
    generate_lift_offs(r, reach);
}

// Single support: every landing on the grid within the limits, times every cadence after it.
void StepTimer::generate_landings(const Round& r, const StepReach& reach) {
  const double lift_off = r.phase.t_start;
  const long first =
      first_grid_point(std::max(lift_off + r.limits.min_single_support, r.t + kAfterNow), r.T);
  const long last = first_grid_point(lift_off + r.limits.max_single_support, r.T);
  // A foot coming down and nearly on the ground lands when planned or earlier, never later.
  const bool touching_down = r.preview.touching_down();
  for (long k = first; k <= last; ++k) {
    const double landing = static_cast<double>(k) * r.T;
    if (landing - lift_off > r.limits.max_single_support + kTimeEpsilon)
      break;
    const bool moved = std::abs(landing - r.current.next_event) > kTimeEpsilon;
    if (moved && !swing_feasible(r.t, r.phase, landing, r.in, r.preview))
      continue;
    if (touching_down && landing > r.current.next_event + kTimeEpsilon)
      continue;
    for (const Cadence& c : r.cadences) {
      StepPlan plan;
      plan.next_event = landing;
      plan.next_swing = r.phase.swing;
      plan.single_support = c.single;
      plan.double_support = c.dbl;
      if (same_plan(plan, r.current))
        continue;
      evaluate(r.t, r.preview, r.in, plan, r.current, c.walking,
               c.cost + config_.deviation_cost * std::abs(landing - r.current.next_event), reach);
    }
  }
}

// Double support: stand, or lift off at one of the next grid points.
void StepTimer::generate_lift_offs(const Round& r, const StepReach& reach) {
  const double t = r.t;
  Preview& preview = r.preview;
  const StepTimingInputs& in = r.in;
  const Phase& phase = r.phase;
  const StepPlan& current = r.current;
  const GaitLimits& limits = r.limits;
  const double T = r.T;
  const auto& cadences = r.cadences;
  const double nominal_single = r.nominal_single;
  const GaitTimeline& timeline = preview.timeline();
  const int next = phase.step_index;
  const double last_landing = next > 0 ? timeline.landing_time(next - 1) : -1e9;
  const double earliest = std::max(t + kAfterNow, last_landing + limits.min_double_support);
  const bool standing =
      !std::isfinite(current.next_event) || phase.kind == Phase::Kind::kInitialDouble;
  // Where a lift-off is preferred: the planned one; from standing, start_delay from now when
  // walking is asked for, as early as possible for balance.
  const double preferred = std::isfinite(current.next_event) ? current.next_event
                           : in.walk                         ? t + config_.start_delay
                                                             : earliest;
  StepPlan stand = current;
  stand.next_event = StepPlan::kNever;
  stand.single_support = nominal_single;
  stand.double_support = cadences[0].dbl;
  if (!same_plan(stand, current))
    evaluate(t, preview, in, stand, current, false, 0.0, reach);
  const long first = first_grid_point(earliest, T);
  const long last = first_grid_point(t + config_.lift_off_window, T);
  for (long k = first; k <= last; ++k) {
    const double lift_off = static_cast<double>(k) * T;
    for (const Foot foot : {phase.swing, other(phase.swing)}) {
      if (foot != phase.swing && !standing)
        continue;  // while walking the feet alternate
      for (const Cadence& c : cadences) {
        StepPlan plan;
        plan.next_event = lift_off;
        plan.next_swing = foot;
        plan.single_support = c.single;
        plan.double_support = c.dbl;
        if (same_plan(plan, current))
          continue;
        evaluate(t, preview, in, plan, current, c.walking,
                 c.cost + config_.deviation_cost * std::abs(lift_off - preferred), reach);
      }
    }
  }
}

// Lexicographic: the margin up to its requirement (more for a switch), then the cost, then the
// margin beyond it.
const StepTimer::Candidate* StepTimer::best_candidate() const {
  const Candidate* best = nullptr;
  for (const Candidate& c : candidates_) {
    const double level1 = std::min(c.margin, 0.0);
    const double best_level1 = best == nullptr ? 0.0 : std::min(best->margin, 0.0);
    const bool better =
        best == nullptr || level1 > best_level1 + 1e-12 ||
        (level1 > best_level1 - 1e-12 &&
         (c.cost < best->cost - 1e-12 || (c.cost < best->cost + 1e-12 && c.margin > best->margin)));
    if (better)
      best = &c;
  }
  return best;
}

const StepTimingDecision& StepTimer::choose(double t, Preview& preview,
                                            const StepTimingInputs& in) {
  const GaitTimeline& timeline = preview.timeline();
  const GaitConfig& gait = timeline.config();
  if (!gait.adaptive) {
    throw std::logic_error("StepTimer::choose: the preview's gait is fixed (GaitConfig.adaptive)");
  }
  const GaitLimits& limits = gait.limits;
  const double T = preview.config().interval;
  const Phase& phase = preview.phase();
  const StepPlan current = timeline.plan_at(t);
  candidates_.clear();
  decision_ = StepTimingDecision{};
  decision_.plan = current;
  if (phase.kind == Phase::Kind::kSingle)
    postponements_ = 0;
  if (phase.kind == Phase::Kind::kFinalDouble)
    return decision_;
  // In double support while walking is asked for: since when (a lift-off postponed again and
  // again stalls as standing does), and whether that is stall_time already.
  if (phase.kind != Phase::Kind::kSingle && in.walk) {
    if (stalled_since_ < 0.0)
      stalled_since_ = t;
  } else {
    stalled_since_ = -1.0;
  }
  stalled_ = config_.stall_time > 0.0 && stalled_since_ >= 0.0 &&
             t - stalled_since_ >= config_.stall_time - kTimeEpsilon;

  const double nominal_single = in.nominal_single > 0.0 ? in.nominal_single : gait.single_support;
  const double nominal_double =
      in.nominal_double > 0.0 ? in.nominal_double : gait.transitional_double_support;
  const std::array<Cadence, 3> cadences = {{
      {nominal_single, std::max(nominal_double, limits.min_double_support), true, 0.0},
      {limits.min_single_support, limits.min_double_support, true, config_.fast_cadence_cost},
      {nominal_single, StepPlan::kNever, false, 0.0},
  }};
  const bool current_walks =
      std::isfinite(current.double_support) &&
      (phase.kind == Phase::Kind::kSingle || std::isfinite(current.next_event));
  // The current plan, as it is (its cadence costs what the same cadence costs below).
  double current_cost = 0.0;
  {
    if (std::abs(current.single_support - limits.min_single_support) < kTimeEpsilon &&
        std::abs(current.double_support - limits.min_double_support) < kTimeEpsilon &&
        std::abs(nominal_single - limits.min_single_support) > kTimeEpsilon) {
      current_cost += config_.fast_cadence_cost;
    }
    // A landing the swing foot can no longer make (it would touch down late, in the air)
    // is kept only if nothing else is left.
    if (phase.kind == Phase::Kind::kSingle &&
        !swing_feasible(t, phase, current.next_event, in, preview)) {
      current_cost += kUnreachableLanding;
    }
    evaluate(t, preview, in, current, current, current_walks, current_cost, preview.reach());
  }
  const Round round{t, preview,       in,           phase,          current, limits,
                    T, current_walks, current_cost, nominal_single, cadences};

  // The nominal bounds, then, when some are already extended or no plan within the nominal ones
  // meets the margin, the recovery bounds of one axis or both. In a swing the reach only grows:
  // its landing point may lie beyond the nominal bounds (they return in double support).
  const StepReach now = preview.reach();
  const bool swinging = phase.kind == Phase::Kind::kSingle;
  const auto allowed = [&](const StepReach& r) { return !swinging || r.contains(now); };
  const StepReach nominal{};
  if (allowed(nominal))
    generate(round, nominal);
  if (config_.recovery_reach && (now.extended() > 0 || best_candidate()->margin < 0.0)) {
    for (const StepReach r :
         {StepReach{true, false}, StepReach{false, true}, StepReach{true, true}}) {
      if (allowed(r))
        generate(round, r);
    }
  }
  // Lexicographic: the margin up to its requirement (more for a switch), then the cost, then
  // the margin beyond it.
  const Candidate* best = best_candidate();
  decision_.candidates = static_cast<int>(candidates_.size());
  decision_.current_margin = candidates_.front().margin;
  decision_.plan = best->plan;
  decision_.margin = best->margin;
  decision_.axis_margin = best->axis_margin;
  decision_.cost = best->cost;
  decision_.reach = best->reach;
  if (!swinging && std::isfinite(current.next_event) &&
      best->plan.next_event > current.next_event + kTimeEpsilon) {
    ++postponements_;
  }
  if (!best->current) {
    preview.plan().replan(t, best->plan);
    preview.set_reach(best->reach);
    decision_.changed = true;
  }
  return decision_;
}

}  // namespace poise::walk
