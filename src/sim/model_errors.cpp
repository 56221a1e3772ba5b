#include "poise/sim/model_errors.hpp"

#include <cmath>
#include <stdexcept>

#include "poise/sim/random.hpp"

namespace poise::sim {

namespace {

[[noreturn]] void fail(const std::string& origin, const std::string& message) {
  throw std::invalid_argument((origin.empty() ? std::string("model errors") : origin) + ": " +
                              message);
}

std::string body_list(const mjModel* m) {
  std::string names;
  for (int b = 1; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    names += (names.empty() ? "" : ", ") + std::string(name ? name : "?");
  }
  return names;
}

// Ids of the bodies `name` selects: one body, or every body but the world for "all".
std::vector<int> select_bodies(const robot::Model& model, const std::string& name,
                               const std::string& origin) {
  const mjModel* m = model.mj();
  std::vector<int> ids;
  if (name == kAllBodies) {
    for (int b = 1; b < m->nbody; ++b)
      ids.push_back(b);
    return ids;
  }
  const int id = mj_name2id(m, mjOBJ_BODY, name.c_str());
  if (id <= 0) {
    fail(origin, "unknown body '" + name + "' in model '" + model.path() +
                     "'; expected one of: all, " + body_list(m));
  }
  ids.push_back(id);
  return ids;
}

void check_scale(double scale, const std::string& origin, const char* what) {
  if (!std::isfinite(scale) || !(scale > 0.0)) {
    fail(origin,
         std::string("expected a positive finite ") + what + ", got " + std::to_string(scale));
  }
}

double robot_mass(const mjModel* m) {
  double mass = 0.0;
  for (int b = 1; b < m->nbody; ++b)
    mass += m->body_mass[b];
  return mass;
}

}  // namespace

bool ModelErrors::empty() const {
  return mass.empty() && com_shift.empty() && friction_scale == 1.0 && torque_limit_scale == 1.0;
}

robot::Model apply_model_errors(const robot::Model& nominal, const ModelErrors& errors,
                                std::uint64_t seed, AppliedModelErrors* applied) {
  const mjModel* m0 = nominal.mj();
  AppliedModelErrors result;
  result.mass_factor.assign(static_cast<std::size_t>(m0->nbody), 1.0);
  result.com_shift.assign(static_cast<std::size_t>(m0->nbody), Eigen::Vector3d::Zero());
  result.nominal_mass = robot_mass(m0);

  // Resolve and draw everything before touching the copy, so errors come out in file order.
  std::mt19937_64 rng = make_generator(seed, RandomStream::kModelErrors);
  for (const MassError& e : errors.mass) {
    if (e.random) {
      check_scale(e.random_min, e.origin, "lower end of the random range");
      check_scale(e.random_max, e.origin, "upper end of the random range");
      if (e.random_min > e.random_max) {
        fail(e.origin, "expected a random range [min, max] with min <= max, got [" +
                           std::to_string(e.random_min) + ", " + std::to_string(e.random_max) +
                           "]");
      }
    } else {
      check_scale(e.scale, e.origin, "mass scale");
    }
    std::uniform_real_distribution<double> uniform(e.random_min, e.random_max);
    for (int b : select_bodies(nominal, e.body, e.origin))
      result.mass_factor[b] *= e.random ? uniform(rng) : e.scale;
  }
  for (const ComShift& e : errors.com_shift) {
    if (!e.offset_body.allFinite())
      fail(e.origin, "expected a finite offset [x, y, z] in m");
    for (int b : select_bodies(nominal, e.body, e.origin))
      result.com_shift[b] += e.offset_body;
  }
  check_scale(errors.friction_scale, errors.friction_origin, "friction scale");
  check_scale(errors.torque_limit_scale, errors.torque_limit_origin, "torque limit scale");

  robot::Model model = nominal.edited([&](mjModel* m) {
    for (int b = 1; b < m->nbody; ++b) {
      const double f = result.mass_factor[b];
      m->body_mass[b] *= f;
      for (int k = 0; k < 3; ++k) {
        m->body_inertia[3 * b + k] *= f;
        m->body_ipos[3 * b + k] += result.com_shift[b][k];
      }
    }
    const double mu = errors.friction_scale;
    for (int g = 0; g < m->ngeom * 3; ++g)
      m->geom_friction[g] *= mu;
    for (int p = 0; p < m->npair * 5; ++p)
      m->pair_friction[p] *= mu;
    const double s = errors.torque_limit_scale;
    for (int a = 0; a < m->nu * 2; ++a) {
      m->actuator_ctrlrange[a] *= s;
      m->actuator_forcerange[a] *= s;
    }
  });
  result.mass = model.mass();
  if (applied != nullptr)
    *applied = std::move(result);
  return model;
}

}  // namespace poise::sim
