// Viewer input state machine, without a window. Camera geometry is cross-checked against
// MuJoCo's own mjv_updateCamera (its eye, forward, up and frustum), not against our formulas.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>
#include <string>

#include "poise/render/camera.hpp"
#include "poise/render/viewer_input.hpp"

namespace poise::render {
namespace {

using Kind = ViewerCommand::Kind;

// MuJoCo's OpenGL camera for our Camera: what mjr_render would use.
struct MujocoCamera {
  Eigen::Vector3d eye, forward, up;
  double near = 0, bottom = 0, top = 0, center = 0;
};

class MujocoCameraReference {
 public:
  MujocoCameraReference() {
    char error[1000] = "";
    model_ = mj_loadXML(POISE_RENDER_TEST_MODEL, nullptr, error, sizeof error);
    if (model_ == nullptr)
      throw std::runtime_error(std::string("test model: ") + error);
    data_ = mj_makeData(model_);
    mj_forward(model_, data_);
    mjv_defaultScene(&scene_);
    mjv_makeScene(model_, &scene_, 100);
  }
  ~MujocoCameraReference() {
    mjv_freeScene(&scene_);
    mj_deleteData(data_);
    mj_deleteModel(model_);
  }
  double fovy_deg() const { return model_->vis.global.fovy; }

  MujocoCamera of(const Camera& c) {
    mjvCamera cam;
    mjv_defaultCamera(&cam);
    cam.type = mjCAMERA_FREE;
    for (int i = 0; i < 3; ++i)
      cam.lookat[i] = c.lookat_world[i];
    cam.distance = c.distance;
    cam.azimuth = c.azimuth_deg;
    cam.elevation = c.elevation_deg;
    mjv_updateCamera(model_, data_, &cam, &scene_);
    // mjr_render without stereo uses the average of the two eyes (each is ipd/2 to the side).
    const mjvGLCamera gl = mjv_averageCamera(&scene_.camera[0], &scene_.camera[1]);
    MujocoCamera out;
    out.eye = Eigen::Vector3f(gl.pos[0], gl.pos[1], gl.pos[2]).cast<double>();
    out.forward = Eigen::Vector3f(gl.forward[0], gl.forward[1], gl.forward[2]).cast<double>();
    out.up = Eigen::Vector3f(gl.up[0], gl.up[1], gl.up[2]).cast<double>();
    out.near = gl.frustum_near;
    out.bottom = gl.frustum_bottom;
    out.top = gl.frustum_top;
    out.center = gl.frustum_center;
    return out;
  }

 private:
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  mjvScene scene_{};
};

// Point on MuJoCo's near plane under window pixel (x, y): glFrustum(center -+ half width,
// bottom, top, near) with half width = aspect * (top - bottom) / 2, as mjr_render sets it.
Eigen::Vector3d near_plane_point(const MujocoCamera& gl, double x_px, double y_px, int w, int h) {
  const double aspect = static_cast<double>(w) / h;
  const double half_width = 0.5 * aspect * (gl.top - gl.bottom);
  const Eigen::Vector3d right = gl.forward.cross(gl.up);
  const double u = gl.center + (2.0 * x_px / w - 1.0) * half_width;
  const double v = gl.bottom + (1.0 - y_px / h) * (gl.top - gl.bottom);
  return gl.eye + gl.near * gl.forward + u * right + v * gl.up;
}

Camera test_camera() {
  Camera c;
  c.lookat_world = {0.3, -0.2, 0.8};
  c.distance = 3.0;
  c.azimuth_deg = 120.0;
  c.elevation_deg = -25.0;
  return c;
}

class ViewerInputTest : public ::testing::Test {
 protected:
  ViewerInputTest() : input(test_camera(), config()) {
    input.set_window_size(kWidth, kHeight);
    input.set_target(target);
  }
  ViewerInputConfig config() {
    ViewerInputConfig c;
    c.fovy_deg = reference.fovy_deg();
    return c;
  }
  static constexpr int kWidth = 1000;
  static constexpr int kHeight = 700;
  MujocoCameraReference reference;
  Eigen::Vector3d target{0.5, -0.3, 1.0};
  ViewerInput input;
};

TEST_F(ViewerInputTest, CameraVectorsAgreeWithMujoco) {
  for (double azimuth : {0.0, 45.0, 120.0, -170.0}) {
    for (double elevation : {-60.0, -10.0, 30.0}) {
      Camera c = test_camera();
      c.azimuth_deg = azimuth;
      c.elevation_deg = elevation;
      const MujocoCamera gl = reference.of(c);
      EXPECT_LT((camera_eye_world(c) - gl.eye).norm(), 1e-5);
      EXPECT_LT((camera_forward_world(c) - gl.forward).norm(), 1e-6);
      EXPECT_LT((camera_up_world(c) - gl.up).norm(), 1e-6);
    }
  }
}

TEST_F(ViewerInputTest, RayThroughPixelMatchesMujocoFrustum) {
  const MujocoCamera gl = reference.of(input.camera());
  for (const auto& [x, y] : {std::pair{0.0, 0.0}, {500.0, 350.0}, {999.0, 10.0}, {120.0, 690.0}}) {
    const Eigen::Vector3d expected =
        (near_plane_point(gl, x, y, kWidth, kHeight) - gl.eye).normalized();
    EXPECT_LT((input.ray_direction_world(x, y) - expected).norm(), 1e-5) << x << "," << y;
  }
}

TEST_F(ViewerInputTest, SpaceTogglesPause) {
  EXPECT_FALSE(input.paused());
  EXPECT_EQ(input.handle_key(Key::kSpace).kind, Kind::kTogglePause);
  EXPECT_TRUE(input.paused());
  input.handle_key(Key::kSpace);
  EXPECT_FALSE(input.paused());
}

TEST_F(ViewerInputTest, PeriodStepsOneTickAndPauses) {
  EXPECT_EQ(input.handle_key(Key::kPeriod).kind, Kind::kStep);
  EXPECT_TRUE(input.paused());
  EXPECT_EQ(input.handle_key(Key::kPeriod).kind, Kind::kStep);
  EXPECT_TRUE(input.paused()) << "stepping again keeps the clock stopped";
}

TEST_F(ViewerInputTest, BackspaceResetsEscapeQuitsOtherKeysDoNothing) {
  EXPECT_EQ(input.handle_key(Key::kBackspace).kind, Kind::kReset);
  EXPECT_EQ(input.handle_key(Key::kEscape).kind, Kind::kQuit);
  EXPECT_EQ(input.handle_key(Key::kOther).kind, Kind::kNone);
  EXPECT_FALSE(input.paused());
}

TEST_F(ViewerInputTest, WalkKeysStepTheCommandWithinItsLimitsAndXStops) {
  const ViewerInputConfig& c = input.config();
  ViewerCommand cmd = input.handle_key(Key::kW);
  EXPECT_EQ(cmd.kind, Kind::kWalk);
  EXPECT_TRUE(cmd.vector_world.isApprox(Eigen::Vector3d(c.walk_speed_step, 0, 0)));
  for (int i = 0; i < 20; ++i)
    cmd = input.handle_key(Key::kW);
  EXPECT_DOUBLE_EQ(cmd.vector_world.x(), c.max_walk_speed) << "clamped";
  cmd = input.handle_key(Key::kA);
  EXPECT_DOUBLE_EQ(cmd.vector_world.y(), c.side_speed_step) << "A: to the left";
  input.handle_key(Key::kD);
  cmd = input.handle_key(Key::kD);
  EXPECT_DOUBLE_EQ(cmd.vector_world.y(), -c.side_speed_step);
  cmd = input.handle_key(Key::kQ);
  EXPECT_DOUBLE_EQ(cmd.vector_world.z(), c.yaw_rate_step) << "Q: turning left";
  for (int i = 0; i < 20; ++i)
    cmd = input.handle_key(Key::kE);
  EXPECT_DOUBLE_EQ(cmd.vector_world.z(), -c.max_yaw_rate);
  cmd = input.handle_key(Key::kS);
  EXPECT_NEAR(cmd.vector_world.x(), c.max_walk_speed - c.walk_speed_step, 1e-12);
  cmd = input.handle_key(Key::kX);
  EXPECT_EQ(cmd.kind, Kind::kWalk);
  EXPECT_TRUE(cmd.vector_world.isZero());
  EXPECT_TRUE(input.walk_command().isZero());
}

TEST_F(ViewerInputTest, ArrowsPushHorizontallyInTheCameraFrame) {
  const MujocoCamera gl = reference.of(input.camera());
  const Eigen::Vector3d away = Eigen::Vector3d(gl.forward.x(), gl.forward.y(), 0).normalized();
  const Eigen::Vector3d right = gl.forward.cross(gl.up);
  const Eigen::Vector3d right_h = Eigen::Vector3d(right.x(), right.y(), 0).normalized();
  const double impulse = input.config().push_impulse_Ns;
  EXPECT_DOUBLE_EQ(impulse, 15.0) << "the documented default";
  const struct {
    Key key;
    Eigen::Vector3d direction;
  } cases[] = {
      {Key::kUp, away}, {Key::kDown, -away}, {Key::kRight, right_h}, {Key::kLeft, -right_h}};
  for (const auto& c : cases) {
    const ViewerCommand command = input.handle_key(c.key);
    EXPECT_EQ(command.kind, Kind::kPush);
    EXPECT_LT((command.vector_world - impulse * c.direction).norm(), 1e-5);
  }
}

TEST(ViewerInputConfigTest, PushImpulseIsConfigurableAndValidated) {
  ViewerInputConfig config;
  config.push_impulse_Ns = 40.0;
  ViewerInput input(Camera{}, config);
  EXPECT_NEAR(input.handle_key(Key::kUp).vector_world.norm(), 40.0, 1e-12);
  config.push_impulse_Ns = -1.0;
  EXPECT_THROW(ViewerInput(Camera{}, config), std::invalid_argument);
}

TEST_F(ViewerInputTest, DraggingTheTargetKeepsItUnderTheCursorInItsHorizontalPlane) {
  const Eigen::Vector2d start = *input.project(target);
  EXPECT_EQ(input.handle_button(MouseButton::kLeft, true, start.x() + 5, start.y() - 5).kind,
            Kind::kNone);
  EXPECT_TRUE(input.dragging_target());
  const Eigen::Vector2d cursor = start + Eigen::Vector2d(80.0, 40.0);
  const ViewerCommand command = input.handle_drag(cursor.x(), cursor.y());
  ASSERT_EQ(command.kind, Kind::kMoveTarget);
  const Eigen::Vector3d moved = command.vector_world;
  EXPECT_NEAR(moved.z(), target.z(), 1e-12) << "a plain drag keeps the height";
  // Independent reference: the target must lie on MuJoCo's ray through the cursor.
  const MujocoCamera gl = reference.of(input.camera());
  const Eigen::Vector3d ray =
      (near_plane_point(gl, cursor.x(), cursor.y(), kWidth, kHeight) - gl.eye).normalized();
  const Eigen::Vector3d to_target = (moved - gl.eye).normalized();
  EXPECT_LT((to_target - ray).norm(), 1e-5);
  EXPECT_LT((*input.project(moved) - cursor).norm(), 1e-6);
  // Releasing ends the drag; further motion only orbits nothing (no button held).
  input.handle_button(MouseButton::kLeft, false, cursor.x(), cursor.y());
  EXPECT_FALSE(input.dragging_target());
  EXPECT_EQ(input.handle_drag(cursor.x() + 50, cursor.y()).kind, Kind::kNone);
}

TEST_F(ViewerInputTest, ShiftDragMovesTheTargetInTheVerticalPlaneFacingTheCamera) {
  const Eigen::Vector2d start = *input.project(target);
  input.handle_button(MouseButton::kLeft, true, start.x(), start.y());
  const ViewerCommand command = input.handle_drag(start.x(), start.y() - 60.0, {.shift = true});
  ASSERT_EQ(command.kind, Kind::kMoveTarget);
  const Eigen::Vector3d forward = camera_forward_world(input.camera());
  const Eigen::Vector3d forward_h = Eigen::Vector3d(forward.x(), forward.y(), 0).normalized();
  EXPECT_NEAR((command.vector_world - target).dot(forward_h), 0.0, 1e-9);
  EXPECT_GT(command.vector_world.z(), target.z() + 0.05) << "cursor up moves the target up";
}

TEST_F(ViewerInputTest, SetTargetIsIgnoredWhileDragging) {
  const Eigen::Vector2d start = *input.project(target);
  input.handle_button(MouseButton::kLeft, true, start.x(), start.y());
  const ViewerCommand moved = input.handle_drag(start.x() + 30, start.y());
  input.set_target(target);  // the scenario has not seen the move yet
  const ViewerCommand again = input.handle_drag(start.x() + 30, start.y());
  EXPECT_LT((again.vector_world - moved.vector_world).norm(), 1e-12);
}

TEST_F(ViewerInputTest, PressAwayFromTheTargetOrbitsTheCamera) {
  const Eigen::Vector2d start = *input.project(target);
  const Eigen::Vector2d away = start + Eigen::Vector2d(input.config().pick_radius_px + 20.0, 0.0);
  input.handle_button(MouseButton::kLeft, true, away.x(), away.y());
  EXPECT_FALSE(input.dragging_target());
  const double azimuth = input.camera().azimuth_deg;
  EXPECT_EQ(input.handle_drag(away.x() + 100.0, away.y()).kind, Kind::kNone);
  EXPECT_NEAR(input.camera().azimuth_deg, azimuth - 100.0 * input.config().rotate_deg_per_px, 1e-9);
  input.handle_drag(away.x() + 100.0, away.y() + 1e6);
  EXPECT_GE(input.camera().elevation_deg, -89.0) << "elevation stays clear of the pole";
}

TEST_F(ViewerInputTest, ControlClickPutsTheTargetUnderTheCursor) {
  const ViewerCommand command =
      input.handle_button(MouseButton::kLeft, true, 100.0, 600.0, {.control = true});
  ASSERT_EQ(command.kind, Kind::kMoveTarget);
  EXPECT_LT((*input.project(command.vector_world) - Eigen::Vector2d(100.0, 600.0)).norm(), 1e-6);
}

TEST_F(ViewerInputTest, RightDragPansAndStopsFollowingFKeyToggles) {
  EXPECT_TRUE(input.following());
  const Eigen::Vector3d lookat = input.camera().lookat_world;
  input.handle_button(MouseButton::kRight, true, 500, 350);
  input.handle_drag(540, 350);
  EXPECT_FALSE(input.following());
  const Eigen::Vector3d moved = input.camera().lookat_world - lookat;
  EXPECT_NEAR(moved.z(), 0.0, 1e-12);
  EXPECT_LT(moved.dot(camera_right_world(input.camera())), 0.0) << "the scene follows the cursor";
  input.handle_key(Key::kF);
  EXPECT_TRUE(input.following());
}

TEST_F(ViewerInputTest, ScrollZoomsWithALowerBound) {
  const double distance = input.camera().distance;
  input.handle_scroll(1.0);
  EXPECT_LT(input.camera().distance, distance);
  input.handle_scroll(-1.0);
  EXPECT_NEAR(input.camera().distance, distance, 1e-12);
  input.handle_scroll(1000.0);
  EXPECT_DOUBLE_EQ(input.camera().distance, input.config().min_distance);
}

TEST_F(ViewerInputTest, PointsBehindTheCameraDoNotProject) {
  const Eigen::Vector3d behind =
      camera_eye_world(input.camera()) - camera_forward_world(input.camera());
  EXPECT_FALSE(input.project(behind).has_value());
}

}  // namespace
}  // namespace poise::render
