// poise_walk_timing_trace: one push on the point-mass walk with adaptive step timing
// (tests/walk/walking_loop.hpp), traced: every 0.05 s from 0.3 s before the push the phase, CoM,
// CoP, timing margin and capture violation; then the footholds and landings. With T_DUMP, the
// step timer's candidates (plan, margins, cost) at that tick.
//   poise_walk_timing_trace DIRECTION_DEG T_PUSH [DV=0.26 m/s] [T_DUMP]
// Environment overrides: COP_X, COP_Y (CoP box half sizes), VREF (walking speed, m/s).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include "walking_loop.hpp"
using namespace poise::walk;
using namespace poise::walk::testing;
int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: poise_walk_timing_trace DIRECTION_DEG T_PUSH [DV] [T_DUMP]\n");
    return 2;
  }
  const double deg = std::atof(argv[1]), t_push = std::atof(argv[2]),
               dv = argc > 3 ? std::atof(argv[3]) : 0.26;
  WalkingOptions o;
  o.adaptive = true;
  if (std::getenv("COP_Y"))
    o.preview.cop_half_size.y() = std::atof(std::getenv("COP_Y"));
  if (std::getenv("COP_X"))
    o.preview.cop_half_size.x() = std::atof(std::getenv("COP_X"));
  o.duration = 6.0;
  if (std::getenv("VREF")) {
    const double v = std::atof(std::getenv("VREF"));
    o.velocity_reference = [v](double) { return Eigen::Vector2d(v, 0.0); };
  }
  o.push_time = t_push;
  o.push = dv * Eigen::Vector2d(std::cos(deg * M_PI / 180), std::sin(deg * M_PI / 180));
  const double t_dump = argc > 4 ? std::atof(argv[4]) : -1;
  o.on_timing = [&](double t, const StepTimer& timer) {
    if (std::abs(t - t_dump) > 1e-6)
      return;
    for (const auto& c : timer.candidates())
      std::printf("  cand ev %.2f swing %s ss %.2f ds %.2f margin %.3f (%.3f %.3f) cost %.3f%s\n",
                  c.plan.next_event, to_string(c.plan.next_swing), c.plan.single_support,
                  c.plan.double_support, c.margin, c.axis_margin.x(), c.axis_margin.y(), c.cost,
                  c.current ? " current" : "");
  };
  const WalkingResult r = run_walking(o);
  for (const auto& s : r.samples) {
    if (s.t < t_push - 0.3 || static_cast<int>(std::lround(s.t * 100)) % 5 != 0)
      continue;
    std::printf(
        "t %.2f kind %d sup %d end %.2f com %.3f %.3f v %.3f %.3f cop %.3f %.3f margin %.3f viol "
        "%.2e\n",
        s.t, (int)s.phase.kind, (int)s.phase.support, s.phase.t_end, s.com.x(), s.com.y(),
        s.com_velocity.x(), s.com_velocity.y(), s.cop.x(), s.cop.y(), s.timing_margin,
        s.capture_violation);
  }
  for (size_t i = 0; i < r.footholds.size(); ++i)
    std::printf("foot %zu %s %.3f %.3f\n", i, to_string(r.footholds[i].foot),
                r.footholds[i].p_world.x(), r.footholds[i].p_world.y());
  for (double l : r.landings)
    std::printf("landing %.2f\n", l);
}
