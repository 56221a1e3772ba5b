// Free (orbit) camera in MuJoCo's convention, and a camera that follows a body.
#pragma once

#include <Eigen/Core>

#include <mujoco/mujoco.h>

#include <string>

namespace poise::render {

// MuJoCo free camera: it looks at `lookat_world` from `distance`; azimuth about world z (0 deg
// looks along +x, 90 deg along +y), elevation negative when looking down.
struct Camera {
  Eigen::Vector3d lookat_world = Eigen::Vector3d(0.0, 0.0, 0.8);
  double distance = 3.5;
  double azimuth_deg = 150.0;
  double elevation_deg = -20.0;
};

// Unit vectors of the camera, world frame (same formulas as mjv_updateCamera).
Eigen::Vector3d camera_forward_world(const Camera& camera);
Eigen::Vector3d camera_up_world(const Camera& camera);
Eigen::Vector3d camera_right_world(const Camera& camera);
Eigen::Vector3d camera_eye_world(const Camera& camera);

// Keeps the lookat point over a body (e.g. the pelvis), low-pass filtered in x and y so the
// walking sway does not shake the picture; the height stays fixed.
class FollowCamera {
 public:
  // body_name empty: the first body below the world (the floating base). Throws
  // std::invalid_argument if the named body does not exist.
  FollowCamera(const mjModel* model, const std::string& body_name, Camera initial,
               double time_constant_s = 0.5);

  // Updates the filter with the body position at sim time t and returns the camera to use.
  const Camera& update(const mjData* data, double t);
  const Camera& camera() const { return camera_; }
  int body_id() const { return body_id_; }

 private:
  int body_id_ = -1;
  Camera camera_;
  double time_constant_s_;
  double last_t_ = 0.0;
  bool started_ = false;
};

}  // namespace poise::render
