#include "poise/render/camera.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace poise::render {
namespace {

double radians(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}

}  // namespace

Eigen::Vector3d camera_forward_world(const Camera& camera) {
  const double az = radians(camera.azimuth_deg);
  const double el = radians(camera.elevation_deg);
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

Eigen::Vector3d camera_up_world(const Camera& camera) {
  const double az = radians(camera.azimuth_deg);
  const double el = radians(camera.elevation_deg);
  return {-std::sin(el) * std::cos(az), -std::sin(el) * std::sin(az), std::cos(el)};
}

Eigen::Vector3d camera_right_world(const Camera& camera) {
  return camera_forward_world(camera).cross(camera_up_world(camera));
}

Eigen::Vector3d camera_eye_world(const Camera& camera) {
  return camera.lookat_world - camera.distance * camera_forward_world(camera);
}

FollowCamera::FollowCamera(const mjModel* model, const std::string& body_name, Camera initial,
                           double time_constant_s)
    : camera_(initial), time_constant_s_(time_constant_s) {
  if (model == nullptr)
    throw std::invalid_argument("FollowCamera: model is null");
  if (time_constant_s < 0.0) {
    throw std::invalid_argument("FollowCamera: time_constant_s must be >= 0, got " +
                                std::to_string(time_constant_s));
  }
  if (body_name.empty()) {
    if (model->nbody < 2)
      throw std::invalid_argument("FollowCamera: the model has no body");
    body_id_ = 1;  // the first body below the world: the floating base of a humanoid
  } else {
    body_id_ = mj_name2id(model, mjOBJ_BODY, body_name.c_str());
    if (body_id_ < 0) {
      throw std::invalid_argument("FollowCamera: no body named '" + body_name +
                                  "' in the model (expected e.g. the pelvis/base link name)");
    }
  }
}

const Camera& FollowCamera::update(const mjData* data, double t) {
  const Eigen::Vector2d p_body_xy(data->xpos[3 * body_id_], data->xpos[3 * body_id_ + 1]);
  const double dt = t - last_t_;
  if (!started_ || time_constant_s_ == 0.0 || dt < 0.0) {
    camera_.lookat_world.head<2>() = p_body_xy;  // first frame, or time went back (reset)
  } else {
    const double alpha = 1.0 - std::exp(-dt / time_constant_s_);
    camera_.lookat_world.head<2>() += alpha * (p_body_xy - camera_.lookat_world.head<2>());
  }
  started_ = true;
  last_t_ = t;
  return camera_;
}

}  // namespace poise::render
