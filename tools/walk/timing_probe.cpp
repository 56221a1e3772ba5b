// poise_walk_timing_probe: a push map of the point-mass walk (tests/walk/walking_loop.hpp), fixed
// against adaptive step timing: 8 directions x 8 instants (1.9, 2.1, ... 3.3 s), "ok" or "--"
// (fell: the CoM 0.3 m from the last two feet at the end, or capturability violated in the last
// second). The walk module's counterpart of `poise pushmap`, for trying timing parameters fast.
//   poise_walk_timing_probe [SPEED=0.2 m/s] [DV=0.26 m/s] [REQUIRED_MARGIN_X] [SWITCH_MARGIN]
//                           [ADAPTIVE_ONLY]
// Environment overrides of the preview: COP_X, COP_Y (CoP box half sizes), STEP_X (step range
// along x, +-), WIDTH, WIDTH_MAX (lateral step range).
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "walking_loop.hpp"

using namespace poise::walk;
using namespace poise::walk::testing;

int main(int argc, char** argv) {
  const double speed = argc > 1 ? std::atof(argv[1]) : 0.2;
  const double dv = argc > 2 ? std::atof(argv[2]) : 0.26;  // m/s
  for (int adaptive = argc > 5 ? 1 : 0; adaptive < 2; ++adaptive) {
    int ok = 0, total = 0;
    std::printf("%s speed %.2f dv %.2f\n", adaptive ? "adaptive" : "fixed", speed, dv);
    for (int d = 0; d < 8; ++d) {
      std::printf("%5d deg:", d * 45);
      for (int i = 0; i < 8; ++i) {
        WalkingOptions o;
        o.adaptive = adaptive;
        if (std::getenv("COP_Y"))
          o.preview.cop_half_size.y() = std::atof(std::getenv("COP_Y"));
        if (std::getenv("COP_X"))
          o.preview.cop_half_size.x() = std::atof(std::getenv("COP_X"));
        if (std::getenv("STEP_X"))
          o.preview.step_x_range =
              Eigen::Vector2d(-std::atof(std::getenv("STEP_X")), std::atof(std::getenv("STEP_X")));
        if (std::getenv("WIDTH_MAX"))
          o.preview.step_lateral_range[1] = std::atof(std::getenv("WIDTH_MAX"));
        if (std::getenv("WIDTH"))
          o.preview.step_lateral_range[0] = std::atof(std::getenv("WIDTH"));
        if (argc > 3)
          o.timing.required_margin.x() = std::atof(argv[3]);
        if (argc > 4)
          o.timing.switch_margin = std::atof(argv[4]);
        o.duration = 8.0;
        o.velocity_reference = [speed](double) { return Eigen::Vector2d(speed, 0.0); };
        o.push_time = 1.9 + 0.2 * i;
        const double a = d * M_PI / 4;
        o.push = dv * Eigen::Vector2d(std::cos(a), std::sin(a));
        const WalkingResult r = run_walking(o);
        // Fell: the CoM far from the last two feet at the end, or capturability violated late.
        const auto& end = r.samples.back();
        const Eigen::Vector2d mid =
            0.5 * (r.footholds.back().p_world + r.footholds[r.footholds.size() - 2].p_world);
        double late_violation = 0.0;
        for (const auto& s : r.samples)
          if (s.t > o.duration - 1.0)
            late_violation = std::max(late_violation, s.capture_violation);
        const bool fine = (end.com - mid).norm() < 0.3 && late_violation < 1e-3;
        ok += fine;
        if (d == 0 && i == 0) {
          std::printf("[landings:");
          for (double l : r.landings)
            if (l < o.push_time)
              std::printf(" %.1f", l);
          std::printf("]");
        }
        ++total;
        std::printf(" %s", fine ? "ok" : "--");
      }
      std::printf("\n");
    }
    std::printf("survived %d/%d\n", ok, total);
  }
}
