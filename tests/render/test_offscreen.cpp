// Headless rendering (skips when EGL is unavailable) and the scene's overlay markers (CPU only).
#include <gtest/gtest.h>
#include <mujoco/mjxmacro.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "box_model.hpp"
#include "poise/render/offscreen.hpp"
#include "poise/render/scene.hpp"
#include "poise/render/viewer_input.hpp"

namespace poise::render {
namespace {

using TestModel = testing::BoxModel;

constexpr int kWidth = 320;
constexpr int kHeight = 240;

std::unique_ptr<OffscreenRenderer> make_renderer(const mjModel* model) {
  return std::make_unique<OffscreenRenderer>(model, kWidth, kHeight);
}

#define SKIP_WITHOUT_EGL(statement)                                                  \
  try {                                                                              \
    statement;                                                                       \
  } catch (const EglUnavailable& e) {                                                \
    GTEST_SKIP() << "no EGL on this machine, headless render skipped: " << e.what(); \
  }

// Pixels that look like the box's red (0.85, 0.15, 0.1) under any lighting.
int count_red(const std::vector<std::uint8_t>& rgb) {
  int n = 0;
  for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
    if (rgb[i] > rgb[i + 1] + 60 && rgb[i] > rgb[i + 2] + 60)
      ++n;
  }
  return n;
}

Camera looking_at_origin() {
  Camera c;
  c.lookat_world = {0.0, 0.0, 0.5};
  c.distance = 3.0;
  c.azimuth_deg = 90.0;
  c.elevation_deg = -20.0;
  return c;
}

TEST(OffscreenRenderer, TheModelIsInTheFrameAndAbsentWhenMovedAway) {
  TestModel m;
  std::unique_ptr<OffscreenRenderer> renderer;
  SKIP_WITHOUT_EGL(renderer = make_renderer(m.model));
  const std::vector<std::uint8_t> with_box = renderer->render(m.data, {}, looking_at_origin());
  ASSERT_EQ(with_box.size(), static_cast<std::size_t>(kWidth * kHeight * 3));
  m.place_box(50.0, 50.0);  // out of view: the "empty scene"
  const std::vector<std::uint8_t> empty = renderer->render(m.data, {}, looking_at_origin());
  const int box_pixels = count_red(with_box);
  EXPECT_GT(box_pixels, kWidth * kHeight / 100) << "the box should cover a visible area";
  EXPECT_EQ(count_red(empty), 0);
  int changed = 0;
  for (std::size_t i = 0; i < empty.size(); i += 3) {
    if (std::memcmp(&empty[i], &with_box[i], 3) != 0)
      ++changed;
  }
  EXPECT_GE(changed, box_pixels);
}

TEST(OffscreenRenderer, RenderingDoesNotWriteTheSimulationData) {
  TestModel m;
  std::unique_ptr<OffscreenRenderer> renderer;
  SKIP_WITHOUT_EGL(renderer = make_renderer(m.model));
  mjData* before = mj_copyData(nullptr, m.model, m.data);
  Overlay overlay;
  overlay.hand_target = Eigen::Vector3d(0.3, 0.0, 1.0);
  renderer->render(m.data, overlay, looking_at_origin());
  // Every array of mjData, field by field (the buffer's alignment padding is not data).
  const mjModel* model = m.model;
#undef MJ_M  // mjxmacro.h spells it for the library; here the sizes come from `model`
#define MJ_M(n) model->n
#define X(type, name, nr, nc)                                                       \
  EXPECT_EQ(std::memcmp(before->name, m.data->name,                                 \
                        sizeof(type) * static_cast<std::size_t>(model->nr) * (nc)), \
            0)                                                                      \
      << "mjData::" #name " changed";
  MJDATA_POINTERS
#undef X
#undef MJ_M
#define MJ_M(n) n
  EXPECT_EQ(before->ncon, m.data->ncon);
  EXPECT_EQ(before->time, m.data->time);
  mj_deleteData(before);
}

TEST(OffscreenRenderer, RowsAreTopDown) {
  TestModel m;
  std::unique_ptr<OffscreenRenderer> renderer;
  SKIP_WITHOUT_EGL(renderer = make_renderer(m.model));
  const std::vector<std::uint8_t> plain = renderer->render(m.data, {}, looking_at_origin());
  Overlay text;
  text.status_line = "status line drawn top-left";
  const std::vector<std::uint8_t> with_text = renderer->render(m.data, text, looking_at_origin());
  int changed_top = 0;
  int changed_bottom = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * kWidth + x) * 3;
      if (std::memcmp(&plain[i], &with_text[i], 3) != 0)
        (y < kHeight / 2 ? changed_top : changed_bottom)++;
    }
  }
  EXPECT_GT(changed_top, 50) << "the text must appear in the first rows";
  EXPECT_EQ(changed_bottom, 0);
}

TEST(OffscreenRenderer, MarkerLandsWhereTheViewerProjectsIt) {
  // Cross-checks ViewerInput::project (used to pick the target with the mouse) against the
  // pixels MuJoCo actually draws.
  TestModel m;
  m.place_box(50.0, 50.0);
  std::unique_ptr<OffscreenRenderer> renderer;
  SKIP_WITHOUT_EGL(renderer = make_renderer(m.model));
  const Eigen::Vector3d target(0.6, 0.4, 1.1);
  Overlay overlay;
  overlay.hand_target = target;
  const Camera camera = looking_at_origin();
  const std::vector<std::uint8_t> rgb = renderer->render(m.data, overlay, camera);
  double sx = 0, sy = 0;
  int n = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * kWidth + x) * 3];
      if (p[1] > p[0] + 50 && p[1] > p[2] + 50) {  // the green target
        sx += x + 0.5;
        sy += y + 0.5;
        ++n;
      }
    }
  }
  ASSERT_GT(n, 10);
  ViewerInputConfig config;
  config.fovy_deg = m.model->vis.global.fovy;
  ViewerInput input(camera, config);
  input.set_window_size(kWidth, kHeight);
  const Eigen::Vector2d projected = *input.project(target);
  EXPECT_NEAR(sx / n, projected.x(), 1.5);
  EXPECT_NEAR(sy / n, projected.y(), 1.5);
}

TEST(OffscreenRenderer, WritesAPng) {
  TestModel m;
  std::unique_ptr<OffscreenRenderer> renderer;
  SKIP_WITHOUT_EGL(renderer = make_renderer(m.model));
  renderer->render(m.data, {}, looking_at_origin());
  const auto path = std::filesystem::temp_directory_path() / "poise_render_test_frame.png";
  renderer->write_png(path);
  EXPECT_GT(std::filesystem::file_size(path), 1000U);
  std::filesystem::remove(path);
}

TEST(OffscreenRenderer, RejectsBadSizes) {
  TestModel m;
  EXPECT_THROW(OffscreenRenderer(m.model, 0, 100), std::invalid_argument);
  EXPECT_THROW(OffscreenRenderer(m.model, 100, 100000), std::invalid_argument);
}

TEST(SceneOverlay, AddsOneGeomPerMarkerWithTheFootstepYaw) {
  TestModel m;
  Scene scene(m.model, {});
  scene.update(m.data, {}, Camera{});
  const int model_geoms = scene.mjv_scene()->ngeom;
  Overlay overlay;
  const double yaw = 0.7;
  overlay.footsteps.push_back(Rect{Eigen::Vector3d(1.0, 2.0, 0.0), yaw, Eigen::Vector2d(0.12, 0.06),
                                   palette::kCurrentSupport});
  overlay.cop_points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0)};
  overlay.capture_point = Eigen::Vector3d(0.2, 0.0, 0.0);
  overlay.hand_target = Eigen::Vector3d(0.4, 0.0, 1.0);
  scene.update(m.data, overlay, Camera{});
  const mjvScene* scn = scene.mjv_scene();
  ASSERT_EQ(scn->ngeom, model_geoms + overlay_geom_count(overlay));
  EXPECT_EQ(overlay_geom_count(overlay), 5);
  const mjvGeom& box = scn->geoms[model_geoms];
  EXPECT_EQ(box.type, mjGEOM_BOX);
  // The box's x axis (first column of its row-major matrix) points along the yaw.
  EXPECT_NEAR(std::atan2(box.mat[3], box.mat[0]), yaw, 1e-6);
  EXPECT_NEAR(box.size[0], 0.12, 1e-6);
  EXPECT_GE(box.pos[2] - box.size[2], 0.0) << "the footstep rests on the ground, not in it";
  const mjvGeom& target = scn->geoms[model_geoms + 4];
  EXPECT_EQ(target.type, mjGEOM_SPHERE);
  EXPECT_NEAR(target.pos[2], 1.0, 1e-6);
}

TEST(SceneOverlay, TooManyMarkersIsAnErrorNotATruncation) {
  TestModel m;
  SceneOptions options;
  options.max_overlay_geoms = 0;
  Scene scene(m.model, options);
  Overlay overlay;
  overlay.cop_points.assign(1000, Eigen::Vector3d::Zero());
  EXPECT_THROW(scene.update(m.data, overlay, Camera{}), std::invalid_argument);
}

}  // namespace
}  // namespace poise::render
