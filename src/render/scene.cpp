#include "poise/render/scene.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace poise::render {
namespace {

void to_float4(const Rgba& c, float out[4]) {
  out[0] = c.r;
  out[1] = c.g;
  out[2] = c.b;
  out[3] = c.a;
}

mjvGeom* next_geom(mjvScene* scn) {
  mjvGeom* geom = scn->geoms + scn->ngeom;
  ++scn->ngeom;
  return geom;
}

void add_sphere(mjvScene* scn, const Eigen::Vector3d& p_world, double radius, const Rgba& color) {
  const mjtNum size[3] = {radius, radius, radius};
  const mjtNum pos[3] = {p_world.x(), p_world.y(), p_world.z()};
  float rgba[4];
  to_float4(color, rgba);
  mjv_initGeom(next_geom(scn), mjGEOM_SPHERE, size, pos, nullptr, rgba);
}

void add_footstep(mjvScene* scn, const Rect& rect, const OverlayStyle& style) {
  const double half_thickness = 0.5 * style.footstep_thickness;
  const mjtNum size[3] = {rect.half_size.x(), rect.half_size.y(), half_thickness};
  const mjtNum pos[3] = {rect.center_world.x(), rect.center_world.y(),
                         rect.center_world.z() + half_thickness + style.ground_clearance};
  const double c = std::cos(rect.yaw_world);
  const double s = std::sin(rect.yaw_world);
  const mjtNum R_rect_world[9] = {c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0};  // row-major
  float rgba[4];
  to_float4(rect.color, rgba);
  mjv_initGeom(next_geom(scn), mjGEOM_BOX, size, pos, R_rect_world, rgba);
}

}  // namespace

int overlay_geom_count(const Overlay& overlay) {
  return static_cast<int>(overlay.footsteps.size() + overlay.cop_points.size()) +
         (overlay.capture_point ? 1 : 0) + (overlay.hand_target ? 1 : 0);
}

void append_overlay_geoms(const Overlay& overlay, const OverlayStyle& style, mjvScene* scn) {
  const int needed = overlay_geom_count(overlay);
  const int room = scn->maxgeom - scn->ngeom;
  if (needed > room) {
    throw std::invalid_argument("render overlay: " + std::to_string(needed) +
                                " markers but room for " + std::to_string(room) +
                                " (raise SceneOptions::max_overlay_geoms)");
  }
  for (const Rect& rect : overlay.footsteps)
    add_footstep(scn, rect, style);
  for (const Eigen::Vector3d& p : overlay.cop_points) {
    add_sphere(scn, p + Eigen::Vector3d(0, 0, style.ground_clearance), style.cop_radius,
               palette::kCop);
  }
  if (overlay.capture_point) {
    add_sphere(scn, *overlay.capture_point, style.capture_point_radius, palette::kCapturePoint);
  }
  if (overlay.hand_target) {
    add_sphere(scn, *overlay.hand_target, style.hand_target_radius, palette::kHandTarget);
  }
}

Scene::Scene(const mjModel* model, SceneOptions options) : model_(model), options_(options) {
  if (model == nullptr)
    throw std::invalid_argument("render Scene: model is null");
  if (options.max_overlay_geoms < 0) {
    throw std::invalid_argument("render Scene: max_overlay_geoms must be >= 0, got " +
                                std::to_string(options.max_overlay_geoms));
  }
  data_copy_ = mj_makeData(model);
  if (data_copy_ == nullptr)
    throw std::runtime_error("render Scene: mj_makeData failed");
  mjv_defaultScene(&scene_);
  // Room for the model's geoms and its decorations (contacts, etc.) plus the overlay.
  mjv_makeScene(model, &scene_, 2 * model->ngeom + 200 + options.max_overlay_geoms);
  mjv_defaultOption(&option_);
  option_.flags[mjVIS_CONTACTPOINT] = options.show_contacts ? 1 : 0;
  option_.flags[mjVIS_CONTACTFORCE] = options.show_contacts ? 1 : 0;
  scene_.flags[mjRND_SHADOW] = options.shadows ? 1 : 0;
  scene_.flags[mjRND_REFLECTION] = options.reflections ? 1 : 0;
  mjv_defaultCamera(&camera_);
  camera_.type = mjCAMERA_FREE;
}

Scene::~Scene() {
  mjv_freeScene(&scene_);
  mj_deleteData(data_copy_);
}

void Scene::update(const mjData* data, const Overlay& overlay, const Camera& camera) {
  if (data == nullptr)
    throw std::invalid_argument("render Scene::update: data is null");
  // mjv_updateScene takes a mutable mjData; give it our copy so the simulation is untouched.
  mj_copyData(data_copy_, model_, data);
  for (int i = 0; i < 3; ++i)
    camera_.lookat[i] = camera.lookat_world[i];
  camera_.distance = camera.distance;
  camera_.azimuth = camera.azimuth_deg;
  camera_.elevation = camera.elevation_deg;
  mjv_updateScene(model_, data_copy_, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  append_overlay_geoms(overlay, options_.style, &scene_);
}

}  // namespace poise::render
