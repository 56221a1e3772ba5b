// poise_walk_demo: runs the point-mass walking loop (walking_loop.hpp) and writes CSV files for
// tools/plot_walk.py. Usage: poise_walk_demo [OUT_PREFIX]  (default build/walk_demo)
// Scenario: 0.2 m/s forward, a 0.3 m/s push to the left at 4.1 s, zero reference after 7.5 s.
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>

#include "walking_loop.hpp"

int main(int argc, char** argv) {
  using namespace poise::walk;
  const std::string prefix = argc > 1 ? argv[1] : "build/walk_demo";
  try {
    testing::WalkingOptions options;
    options.duration = 11.5;
    options.push_time = 4.1;  // 0.1 s before the left foot lands (see test_walking.cpp)
    options.push = Eigen::Vector2d(0.0, 0.3);
    options.velocity_reference = [](double t) {
      return t < 7.5 ? Eigen::Vector2d(0.2, 0.0) : Eigen::Vector2d::Zero();
    };
    const testing::WalkingResult result = testing::run_walking(options);

    std::ofstream samples(prefix + "_samples.csv");
    samples << "t,com_x,com_y,com_vx,com_vy,cop_x,cop_y,double_support,support,swing_x,swing_y,"
               "swing_z,cop_outside,capture_violation,iterations\n";
    for (const auto& s : result.samples) {
      samples << s.t << ',' << s.com.x() << ',' << s.com.y() << ',' << s.com_velocity.x() << ','
              << s.com_velocity.y() << ',' << s.cop.x() << ',' << s.cop.y() << ','
              << s.phase.double_support << ',' << to_string(s.phase.support) << ',' << s.swing.x()
              << ',' << s.swing.y() << ',' << s.swing.z() << ',' << s.cop_outside << ','
              << s.capture_violation << ',' << s.iterations << '\n';
    }
    std::ofstream steps(prefix + "_steps.csv");
    steps << "foot,x,y,yaw,half_x,half_y\n";
    for (const auto& f : result.footholds) {
      steps << to_string(f.foot) << ',' << f.p_world.x() << ',' << f.p_world.y() << ',' << f.yaw
            << ',' << options.preview.cop_half_size.x() << ',' << options.preview.cop_half_size.y()
            << '\n';
    }
    std::printf(
        "%zu samples, %zu footholds, max CoP outside %.3g m, %d failed solves -> %s_*.csv\n",
        result.samples.size(), result.footholds.size(), result.max_cop_outside,
        result.failed_solves, prefix.c_str());
    return result.failed_solves == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "poise_walk_demo: %s\n", e.what());
    return 2;
  }
}
