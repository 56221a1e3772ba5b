// The render tests' scene: a free box on a plane (POISE_RENDER_TEST_MODEL), loaded with its own
// mjData and kinematics computed.
#pragma once

#include <mujoco/mujoco.h>

#include <stdexcept>
#include <string>

namespace poise::render::testing {

struct BoxModel {
  BoxModel() {
    char error[1000] = "";
    model = mj_loadXML(POISE_RENDER_TEST_MODEL, nullptr, error, sizeof error);
    if (model == nullptr)
      throw std::runtime_error(std::string("test model: ") + error);
    data = mj_makeData(model);
    mj_forward(model, data);
  }
  ~BoxModel() {
    mj_deleteData(data);
    mj_deleteModel(model);
  }
  BoxModel(const BoxModel&) = delete;
  BoxModel& operator=(const BoxModel&) = delete;

  // Moves the box (free joint: position first) and recomputes the kinematics.
  void place_box(double x, double y) {
    data->qpos[0] = x;
    data->qpos[1] = y;
    mj_forward(model, data);
  }

  mjModel* model = nullptr;
  mjData* data = nullptr;
};

}  // namespace poise::render::testing
