// poise render's log replay (apps/poise/log_video.hpp) on a synthetic log.csv for the humanoid:
// the overlay follows the columns, bad logs are errors naming the file and the row/column.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "log_video.hpp"
#include "poise/robot/model.hpp"

namespace poise::app {
namespace {

const std::filesystem::path kModel = POISE_RENDER_HUMANOID_MODEL;

std::filesystem::path write_log(const std::string& name, const robot::Model& model, bool with_q,
                                int rows, bool short_last_row = false) {
  const auto path = std::filesystem::temp_directory_path() / ("poise_render_" + name + ".csv");
  std::ofstream out(path);
  out << "t";
  if (with_q) {
    for (int i = 0; i < model.nq(); ++i)
      out << ",q_" << i;
  }
  out << ",left_held,right_held,step0_x,step0_y,step1_x,step1_y,cop_x,cop_y,capture_x,capture_y,"
         "target_x,target_y,target_z,solve_ms,iterations\n";
  const Eigen::VectorXd q = model.keyframe("half_sitting");
  for (int r = 0; r < rows; ++r) {
    out << 0.005 * r;
    if (with_q) {
      for (int i = 0; i < model.nq(); ++i)
        out << "," << q[i];
    }
    const bool single_support = r % 2 == 1;  // alternate DS / left-only support
    out << ",1," << (single_support ? 0 : 1) << ",0.2,-0.1,nan,nan,0.01,0.0,0.02,0.0,"
        << (r == 0 ? "nan,nan,nan" : "0.8,-0.3,0.8") << ",0.5,3\n";
  }
  if (short_last_row)
    out << "1.0,0.5\n";
  return path;
}

TEST(LogReplay, OverlayFollowsTheLoggedColumns) {
  const robot::Model model = robot::Model::load(kModel.string());
  LogReplay replay(write_log("replay_ok", model, true, 2), model);
  ASSERT_TRUE(replay.next());
  EXPECT_EQ(replay.overlay().footsteps.size(), 3U) << "two held soles + step0 (step1 is NaN)";
  EXPECT_FALSE(replay.overlay().hand_target.has_value()) << "NaN target: none drawn";
  ASSERT_TRUE(replay.overlay().capture_point.has_value());
  EXPECT_NEAR(replay.overlay().capture_point->x(), 0.02, 1e-12);
  // The held soles are drawn where the model's sole sites are for the logged q.
  const int left_sole = model.site_id(robot::Site::kLeftSole);
  EXPECT_NEAR(replay.overlay().footsteps[0].center_world.x(),
              replay.data()->site_xpos[3 * left_sole], 1e-12);
  EXPECT_NEAR(replay.overlay().footsteps[0].center_world.y(),
              replay.data()->site_xpos[3 * left_sole + 1], 1e-12);
  ASSERT_TRUE(replay.next());
  EXPECT_NEAR(replay.time(), 0.005, 1e-12);
  EXPECT_EQ(replay.overlay().footsteps.size(), 2U) << "left support + step0";
  ASSERT_TRUE(replay.overlay().hand_target.has_value());
  EXPECT_NEAR(replay.overlay().hand_target->z(), 0.8, 1e-12);
  EXPECT_FALSE(replay.next());
}

TEST(LogReplay, MissingColumnIsNamed) {
  const robot::Model model = robot::Model::load(kModel.string());
  try {
    LogReplay replay(write_log("replay_no_q", model, false, 1), model);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'q_0'"), std::string::npos) << e.what();
  }
}

TEST(LogReplay, ShortRowIsNamed) {
  const robot::Model model = robot::Model::load(kModel.string());
  LogReplay replay(write_log("replay_short", model, true, 1, true), model);
  ASSERT_TRUE(replay.next());
  try {
    replay.next();
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":3: row too short"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace poise::app
