// Controller-level tests: the level map from configuration, torques against MuJoCo's inverse
// dynamics at a solved tick, fallbacks, and short closed loops in the simulator's ideal
// integration (sim::Simulator, the one `poise run --simulation ideal` uses).
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>
#include <filesystem>
#include <fstream>

#include <Eigen/Dense>

#include <cmath>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "poise/sim/simulator.hpp"
#include "poise/wbc/controller.hpp"

namespace poise::wbc {
namespace {

const robot::Model& hrp2() {
  static const robot::Model model = robot::Model::load(POISE_HRP2LIKE_MODEL);
  return model;
}

std::set<std::string> owners_of_level(const Controller& c, int level) {
  std::set<std::string> names;
  for (int r = 0; r < c.problem().levels[level].rows(); ++r) {
    names.insert(std::string(c.row_owner(level, r)));
  }
  return names;
}

TEST(Levels, PapersHierarchyFollowsTheThesisSplit) {
  Controller c(hrp2(), ControllerConfig::paper());
  const hls::Problem& p = c.problem();
  ASSERT_EQ(p.num_levels(), 5);
  EXPECT_EQ(p.levels[0].rows(), 0);  // simple bounds only
  EXPECT_EQ(p.levels[0].bounds.size(),
            (hrp2().nv() - 6) + 2 * (kGeneratorsPerFoot + kMomentsPerFoot) +
                2 * c.preview().intervals() + 2 * c.preview().max_steps());
  EXPECT_EQ(owners_of_level(c, 1),
            (std::set<std::string>{"dynamics", "torque_limits", "contacts_held", "cop_in_sole",
                                   "torsional_friction", "com_height", "com_coupling",
                                   "swing_coupling"}));
  EXPECT_EQ(owners_of_level(c, 2), (std::set<std::string>{"capturability"}));
  EXPECT_EQ(owners_of_level(c, 3),
            (std::set<std::string>{"torso_orientation", "swing_orientation"}));
  EXPECT_EQ(owners_of_level(c, 4),
            (std::set<std::string>{"hand", "posture", "swing_jerk", "cop_centering", "cop_velocity",
                                   "contact_forces"}));
  EXPECT_EQ(c.layout().num_variables, p.num_variables);
}

// The default controller (Hierarchy::standard()): the paper's split with the surface torsion on
// level 1, and the torso's and the pelvis' orientations, the angular momentum and the walk task
// among the weighted objectives.
TEST(Levels, DefaultHierarchyIsThePapersWithTheTorsoWeighted) {
  Controller c(hrp2(), ControllerConfig{});
  const hls::Problem& p = c.problem();
  ASSERT_EQ(p.num_levels(), 5);
  EXPECT_EQ(owners_of_level(c, 1),
            (std::set<std::string>{"dynamics", "torque_limits", "contacts_held", "cop_in_sole",
                                   "torsional_friction", "surface_torsion", "com_height",
                                   "com_coupling", "swing_coupling"}));
  EXPECT_EQ(owners_of_level(c, 2), (std::set<std::string>{"capturability"}));
  EXPECT_EQ(owners_of_level(c, 3), (std::set<std::string>{"swing_orientation"}));
  EXPECT_EQ(owners_of_level(c, 4),
            (std::set<std::string>{"torso_orientation", "pelvis_orientation", "angular_momentum",
                                   "hand", "posture", "swing_jerk", "cop_centering", "cop_velocity",
                                   "contact_forces", "walk"}));
  EXPECT_TRUE(c.config().gait.adaptive);
  EXPECT_TRUE(c.config().turning.enabled);
}

TEST(Levels, PlacementIsConfiguration) {
  ControllerConfig config;
  config.hierarchy.at("capturability").enabled = false;  // ablation: level 2 disappears
  config.hierarchy.at("torso_orientation").level = 4;    // moved among the weighted objectives
  config.hierarchy.at("swing_orientation").enabled = false;
  config.hierarchy.at("current_cop").enabled = true;  // optional task, off by default
  config.hierarchy.at("current_cop").level = 1;
  Controller c(hrp2(), config);
  ASSERT_EQ(c.problem().num_levels(), 3);
  EXPECT_TRUE(owners_of_level(c, 2).count("torso_orientation"));
  EXPECT_FALSE(owners_of_level(c, 2).count("swing_orientation"));
  EXPECT_TRUE(owners_of_level(c, 1).count("current_cop"));
  for (int k = 0; k < 3; ++k)
    EXPECT_FALSE(owners_of_level(c, k).count("capturability"));
}

// The paper's hierarchy with a fixed hand target.
ControllerConfig with_hand_target(const Eigen::Vector3d& p) {
  ControllerConfig config;
  config.hierarchy.at("hand").params["target"] = {p.x(), p.y(), p.z()};
  return config;
}

TEST(Tick, TorquesAgreeWithMujocoInverseDynamics) {
  const robot::Model& model = hrp2();
  Controller c(model, with_hand_target(Eigen::Vector3d(1.0, -0.3, 0.8)));
  const Eigen::VectorXd q = model.keyframe("half_sitting");
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(model.nv());
  c.reset(0.0, q, v);
  const TickReport& r = c.tick(0.0, q, v);
  ASSERT_TRUE(r.ok) << r.status;
  ASSERT_TRUE(c.tau().allFinite());
  // Independent: MuJoCo's inverse dynamics at q̈ minus the reported contact wrenches applied at
  // the soles (mj_applyFT). Lift the robot so mj_inverse sees no floor contact; only z changes.
  mjData* d = mj_makeData(model.mj());
  Eigen::VectorXd q_lift = q;
  q_lift[2] += 1.0;
  Eigen::Map<Eigen::VectorXd>(d->qpos, model.nq()) = q_lift;
  Eigen::Map<Eigen::VectorXd>(d->qvel, model.nv()) = v;
  Eigen::Map<Eigen::VectorXd>(d->qacc, model.nv()) = c.qdd();
  mj_inverse(model.mj(), d);
  Eigen::VectorXd expected = Eigen::Map<Eigen::VectorXd>(d->qfrc_inverse, model.nv());
  for (int f = 0; f < 2; ++f) {
    const robot::Site site = f == 0 ? robot::Site::kLeftSole : robot::Site::kRightSole;
    Eigen::Vector3d force = r.wrenches[f].force_world, torque = r.wrenches[f].moment_world;
    Eigen::Vector3d point = c.robot_data().frame(site).p_world + Eigen::Vector3d(0, 0, 1.0);
    Eigen::VectorXd qfrc = Eigen::VectorXd::Zero(model.nv());
    mj_applyFT(model.mj(), d, force.data(), torque.data(), point.data(),
               model.mj()->site_bodyid[model.site_id(site)], qfrc.data());
    expected -= qfrc;
  }
  mj_deleteData(d);
  // The floating base needs no actuator: the dynamics rows (level 1) hold.
  EXPECT_LT(expected.head(6).norm(), 1e-6 * model.mass() * 9.81);
  EXPECT_LT((c.tau() - expected.tail(model.num_actuated())).norm(), 1e-6 * (1 + c.tau().norm()));
  // Gravity is carried by the feet.
  const double fz = r.wrenches[0].force_world.z() + r.wrenches[1].force_world.z();
  EXPECT_NEAR(fz, model.mass() * 9.81, 0.2 * model.mass() * 9.81);
  EXPECT_GT(r.variables, 0);
  EXPECT_GT(r.equalities, 0);
  EXPECT_GT(r.inequalities, 0);
}

TEST(Tick, NonFiniteStateFallsBackWithoutNan) {
  const robot::Model& model = hrp2();
  Controller c(model, ControllerConfig{});
  Eigen::VectorXd q = model.keyframe("half_sitting");
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(model.nv());
  c.reset(0.0, q, v);
  ASSERT_TRUE(c.tick(0.0, q, v).ok);
  const Eigen::VectorXd tau_before = c.tau();
  q[10] = std::nan("");
  const TickReport& r = c.tick(0.005, q, v);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(std::string(r.status).find("non-finite"), std::string::npos);
  EXPECT_TRUE(c.tau().allFinite());
  EXPECT_EQ(c.tau(), tau_before);
  EXPECT_THROW(c.reset(0.0, q, v), std::invalid_argument);
}

// The joint disturbance observer: the measured velocity follows the solved q̈ plus a constant
// acceleration d on one joint (what a torque the model misses does) minus the compensation; the
// estimate converges to d, and without the offset (the model is right) it stays zero.
double estimated_joint_disturbance(double d, double gain, int ticks, double max_acc = 10.0) {
  const robot::Model& model = hrp2();
  ControllerConfig config;
  config.joint_disturbance.gain = gain;
  config.joint_disturbance.max_acceleration = max_acc;
  config.velocity_filter.gain = 1.0;
  Controller c(model, config);
  const Eigen::VectorXd q = model.keyframe("half_sitting");
  Eigen::VectorXd v = Eigen::VectorXd::Zero(model.nv());
  c.reset(0.0, q, v);
  const double dt = 0.005;
  const int joint = model.nv() - 3;  // an actuated joint of the left arm
  for (int k = 0; k < ticks; ++k) {
    const TickReport& r = c.tick(k * dt, q, v);
    EXPECT_TRUE(r.ok) << r.status;
    // The plant: the solved q̈, plus d on one joint, minus what the torques compensate (M_aa d̂ on
    // the actuated joints: d̂ on that joint, the only one with a non-zero estimate).
    v += dt * c.qdd();
    v[joint] += dt * (d - r.joint_disturbance_max);
  }
  return c.report().joint_disturbance_max;
}

TEST(Tick, JointDisturbanceEstimateConvergesToAConstantOffset) {
  // 3 s at gain 2/s: e^-6 of the initial error is left.
  EXPECT_NEAR(estimated_joint_disturbance(0.5, 2.0, 600), 0.5, 0.01);
  EXPECT_LT(estimated_joint_disturbance(0.0, 2.0, 600), 1e-6);
  EXPECT_EQ(estimated_joint_disturbance(0.5, 0.0, 50), 0.0) << "off";
  // Clipped to max_acceleration.
  EXPECT_NEAR(estimated_joint_disturbance(0.5, 2.0, 600, 0.2), 0.2, 1e-9);
}

// The default controller holds the joint disturbance estimate of a held sole's leg (docs/wbc.md,
// "Joint disturbance estimate"); the paper's controller keeps its earlier results without.
TEST(Config, TheDefaultHoldsTheEstimateOfAHeldLegAndThePapersDoesNot) {
  EXPECT_TRUE(ControllerConfig{}.joint_disturbance.hold_in_contact);
  EXPECT_FALSE(ControllerConfig::paper().joint_disturbance.hold_in_contact);
  EXPECT_TRUE(ControllerConfig(hrp2()).joint_disturbance.hold_in_contact);
  EXPECT_FALSE(ControllerConfig::paper(hrp2()).joint_disturbance.hold_in_contact);
}

// The default controller steps in 0.875 of the robot's nominal step duration, on the preview's
// grid; the paper's in the nominal one (docs/wbc.md, "Walking speed").
TEST(Config, TheDefaultStepsFasterThanTheNominalCadence) {
  EXPECT_NEAR(ControllerConfig{}.gait.single_support, 0.6, 1e-12);
  EXPECT_NEAR(ControllerConfig(hrp2()).gait.single_support, 0.6, 1e-12);
  EXPECT_NEAR(ControllerConfig::paper().gait.single_support, 0.7, 1e-12);
  EXPECT_NEAR(ControllerConfig::paper(hrp2()).gait.single_support, 0.7, 1e-12);
  const robot::Model child = robot::Model::load(POISE_ICUBLIKE_DESCRIPTION);
  ASSERT_NEAR(child.walking().step_duration, 0.7, 1e-12);
  EXPECT_NEAR(ControllerConfig(child).gait.single_support, 0.5, 1e-12)
      << "0.6125 s: 0.6 on the grid";
  ControllerConfig bad;
  bad.step_duration_scale = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Config, DisturbanceAndFilterSettingsAreChecked) {
  for (const auto& set : std::vector<std::function<void(ControllerConfig&)>>{
           [](ControllerConfig& c) { c.velocity_filter.gain = 0.0; },
           [](ControllerConfig& c) { c.velocity_filter.gain = 1.5; },
           [](ControllerConfig& c) { c.joint_disturbance.gain = -1.0; },
           [](ControllerConfig& c) { c.com_disturbance.max_offset = std::nan(""); }}) {
    ControllerConfig config;
    set(config);
    EXPECT_THROW(config.validate(), std::invalid_argument);
  }
}

TEST(Config, ABadSolveBudgetIsNamed) {
  const auto message = [](const std::function<void(ControllerConfig&)>& set) {
    ControllerConfig config;
    set(config);
    try {
      config.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([](ControllerConfig& c) {
              c.solve_budget.time_ms = -1.0;
            }).find("ControllerConfig.solve_budget.time_ms: expected a finite number >= 0"),
            std::string::npos);
  EXPECT_NE(message([](ControllerConfig& c) {
              c.solve_budget.time_ms = std::nan("");
            }).find("solve_budget.time_ms"),
            std::string::npos);
  EXPECT_NE(message([](ControllerConfig& c) {
              c.solve_budget.iterations = -3;
            }).find("ControllerConfig.solve_budget.iterations: expected an integer >= 0"),
            std::string::npos);
  EXPECT_EQ(message([](ControllerConfig& c) { c.solve_budget = {0.0, 0}; }), "no error");
}

// The closed loop used by the smoke tests below.
struct LoopStats {
  double t_end = 0.0;
  bool fell = false;
  bool all_ok = true;
  double max_violation_l01 = 0.0;  // max over ticks of level 0 and 1 violations
  Eigen::Vector3d com_start = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_end = Eigen::Vector3d::Zero();
  double max_com_deviation_xy = 0.0;
  bool finite = true;
};

struct RunResult {
  LoopStats stats;
  std::vector<walk::Footstep> landed;
  Eigen::Vector3d hand = Eigen::Vector3d::Zero();
  double last_capture_violation = 0.0;
};

struct Push {
  double t = -1.0;
  Eigen::Vector3d impulse_world = Eigen::Vector3d::Zero();
};

sim::SimConfig ideal_integration() {
  sim::SimConfig config;
  config.mode = sim::Mode::kIdeal;
  return config;
}

RunResult run_ideal(const ControllerConfig& config, double duration, const Push& push = {}) {
  const robot::Model& model = hrp2();
  Controller c(model, config);
  sim::Simulator plant(model, ideal_integration());
  const double dt = plant.config().control_period;
  c.reset(0.0, plant.q(), plant.v());
  RunResult out;
  out.stats.com_start = c.robot_data().com();
  const int ticks = static_cast<int>(duration / dt + 0.5);
  for (int i = 0; i < ticks; ++i) {
    if (push.t >= 0.0 && std::abs(i * dt - push.t) < 0.5 * dt) {
      plant.apply_impulse(robot::Site::kTorso, push.impulse_world, c.contacts());
    }
    const TickReport& r = c.tick(i * dt, plant.q(), plant.v());
    if (r.level_violation.size() >= 3)
      out.last_capture_violation = r.level_violation[2];
    out.stats.all_ok = out.stats.all_ok && r.ok;
    out.stats.finite = out.stats.finite && c.tau().allFinite() && c.qdd().allFinite();
    if (r.level_violation.size() >= 2) {
      out.stats.max_violation_l01 =
          std::max(out.stats.max_violation_l01, r.level_violation.head(2).maxCoeff());
    }
    const Eigen::Vector3d com = c.robot_data().com();
    out.stats.max_com_deviation_xy =
        std::max(out.stats.max_com_deviation_xy, (com - out.stats.com_start).head<2>().norm());
    if (plant.q()[2] < 0.4 || !plant.q().allFinite()) {
      out.stats.fell = true;
      break;
    }
    plant.step({}, c.qdd(), c.contacts());
    out.stats.t_end = (i + 1) * dt;
  }
  out.stats.com_end = c.robot_data().com();
  out.landed = c.footstep_record();
  out.hand = c.robot_data().frame(robot::Site::kRightHand).p_world;
  return out;
}

TEST(ClosedLoop, StandsStillInDoubleSupport) {
  ControllerConfig config;
  config.gait.num_steps = 0;                   // initial DS, then the final DS forever
  const RunResult r = run_ideal(config, 1.5);  // the hand task has no target: inert rows
  EXPECT_FALSE(r.stats.fell);
  EXPECT_TRUE(r.stats.all_ok);
  EXPECT_TRUE(r.stats.finite);
  EXPECT_LT(r.stats.max_com_deviation_xy, 0.03);
  EXPECT_LT(r.stats.max_violation_l01, 1e-6);
}

TEST(ClosedLoop, WalksTowardsAnOutOfReachTarget) {
  const RunResult r = run_ideal(with_hand_target(Eigen::Vector3d(1.0, -0.3, 0.8)), 3.5);
  EXPECT_FALSE(r.stats.fell);
  EXPECT_TRUE(r.stats.finite);
  EXPECT_LT(r.stats.max_violation_l01, 1e-6);
  // Steps were taken and they went forward: the last landed foot is ahead of the start.
  ASSERT_GE(r.landed.size(), 5u);
  EXPECT_GT(r.landed.back().p_world.x(), 0.1);
  EXPECT_GT(r.stats.com_end.x() - r.stats.com_start.x(), 0.1);
}

TEST(ClosedLoop, RecoversFromThePapersSidePush) {
  // Paper, test 2: 15 N·s from the right at 2.5 s while walking to the target.
  Push push;
  push.t = 2.5;
  push.impulse_world = Eigen::Vector3d(0.0, 15.0, 0.0);
  const RunResult r = run_ideal(with_hand_target(Eigen::Vector3d(1.0, -0.3, 0.8)), 4.5, push);
  EXPECT_FALSE(r.stats.fell);
  EXPECT_TRUE(r.stats.finite);
  EXPECT_LT(r.stats.max_violation_l01, 1e-6);
  EXPECT_LT(r.last_capture_violation, 1e-6);  // capturable again two steps later
}

// The warm start drops the states that no longer apply. At a tick at which the step timer
// re-timed the plan it holds none of the preview's CoP and step bounds at a side: the new times
// move every later CoP and landing, and the old states made the warm solve take up to 186
// changes on a soak (docs/hls.md). At a tick whose soles held differ from the last solution's
// (a lift-off, a landing) the rows tied to a held sole (its CoP, its torsion) start inactive.
// On the other ticks the states are carried over (the walk to the target holds some of each at
// a side).
TEST(ClosedLoop, TheWarmStartDropsTheStatesThatNoLongerApply) {
  const robot::Model& model = hrp2();
  Controller c(model, with_hand_target(Eigen::Vector3d(1.0, -0.3, 0.8)));
  sim::Simulator plant(model, ideal_integration());
  const double dt = plant.config().control_period;
  c.reset(0.0, plant.q(), plant.v());
  const auto held_at_a_side = [&](const hls::WarmStart& guess,
                                  std::initializer_list<const char*> names) {
    int count = 0;
    for (const char* name : names) {
      const TaskInfo& info = c.task_info(c.find_task(name));
      const hls::LevelActiveSet& level = (*guess.active)[info.level];
      const auto& states = info.kind == RowKind::kBounds ? level.bounds : level.general;
      for (int row = info.first_row; row < info.first_row + info.rows; ++row) {
        count += states[row] == hls::ActiveState::kLower || states[row] == hls::ActiveState::kUpper;
      }
    }
    return count;
  };
  robot::SoleContacts contacts_before = c.contacts();
  int retimed = 0, preview_carried = 0, contacts_changed = 0, contact_rows_carried = 0;
  for (int i = 0; i < static_cast<int>(4.0 / dt); ++i) {
    if (i == static_cast<int>(2.5 / dt))
      plant.apply_impulse(robot::Site::kTorso, Eigen::Vector3d(0.0, 15.0, 0.0), c.contacts());
    const TickReport& r = c.tick(i * dt, plant.q(), plant.v());
    ASSERT_TRUE(r.ok) << "t = " << i * dt;
    const hls::WarmStart guess = c.warm_start();
    if (guess.active != nullptr) {
      const int preview = held_at_a_side(guess, {"cop_bounds", "step_bounds"});
      const int contact =
          held_at_a_side(guess, {"cop_in_sole", "torsional_friction", "surface_torsion"});
      if (c.preview().retimed()) {
        ++retimed;
        EXPECT_EQ(preview, 0) << "t = " << i * dt;
      } else {
        preview_carried += preview > 0;
      }
      if (c.contacts() != contacts_before) {
        ++contacts_changed;
        EXPECT_EQ(contact, 0) << "t = " << i * dt;
      } else {
        contact_rows_carried += contact > 0;
      }
    }
    contacts_before = c.contacts();
    plant.step({}, c.qdd(), c.contacts());
  }
  EXPECT_GE(retimed, 3);
  EXPECT_GT(preview_carried, 100);
  EXPECT_GE(contacts_changed, 4);
  EXPECT_GT(contact_rows_carried, 100);
}

// The paper's ablation (its fixed timeline steps on; the default controller stands instead).
TEST(ClosedLoop, WithoutTheHandObjectiveItStepsInPlace) {
  ControllerConfig config = ControllerConfig::paper();
  config.hierarchy.at("hand").enabled = false;
  const RunResult r = run_ideal(config, 3.5);
  EXPECT_FALSE(r.stats.fell);
  ASSERT_GE(r.landed.size(), 5u);
  for (const walk::Footstep& f : r.landed)
    EXPECT_LT(std::abs(f.p_world.x()), 0.08);
}

// The library's defaults are the HRP-2-like robot's: ControllerConfig(model) of its description
// changes none of them (so today's results stay), and another robot's description changes each.
TEST(ControllerConfigForARobot, HrpTwoLikeDescriptionKeepsEveryDefault) {
  const ControllerConfig defaults;
  const ControllerConfig mine(hrp2());
  EXPECT_EQ(mine.preview.step_x_range, defaults.preview.step_x_range);
  EXPECT_EQ(mine.preview.step_lateral_range, defaults.preview.step_lateral_range);
  EXPECT_EQ(mine.preview.recovery_step_x_range, defaults.preview.recovery_step_x_range);
  EXPECT_EQ(mine.preview.recovery_step_lateral_range, defaults.preview.recovery_step_lateral_range);
  EXPECT_EQ(mine.preview.step_height, defaults.preview.step_height);
  EXPECT_EQ(mine.preview.com_height, defaults.preview.com_height);
  EXPECT_EQ(mine.preview.cop_half_size, defaults.preview.cop_half_size);
  EXPECT_EQ(mine.preview.sole_half_size, defaults.preview.sole_half_size);
  EXPECT_EQ(mine.gait.single_support, defaults.gait.single_support);
  EXPECT_EQ(mine.gait.transitional_double_support, defaults.gait.transitional_double_support);
  EXPECT_EQ(mine.stepping.min_horizontal_reach, defaults.stepping.min_horizontal_reach);
  EXPECT_EQ(mine.turning.distance, defaults.turning.distance);
  EXPECT_EQ(mine.hierarchy.at("posture").params, defaults.hierarchy.at("posture").params);

  const std::string dir = testing::TempDir() + "poise_config_for_a_robot";
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(dir + "/robot.yaml");
    out << "model: " << POISE_HRP2LIKE_MODEL << "\nwalking: {stance_width: 0.21, step_height: "
        << "0.05, step_duration: 1.0}\n";
  }
  const robot::Model other = robot::Model::load(dir + "/robot.yaml");
  const ControllerConfig theirs(other);
  EXPECT_EQ(theirs.preview.step_height, 0.05);
  EXPECT_NEAR(theirs.preview.step_lateral_range[0], 0.21, 1e-12);
  // The default controller's steps: 0.875 of the description's 1.0 s, on the 0.1 s grid (0.9 s),
  // minus the 0.1 s double support.
  EXPECT_NEAR(theirs.gait.single_support, 0.8, 1e-12);
  EXPECT_NEAR(ControllerConfig::paper(other).gait.single_support, 0.9, 1e-12);
  // Derived (0.28 L), then twice that forward in the default controller (forward_step_scale).
  EXPECT_NEAR(theirs.preview.step_x_range[1], 2.0 * 0.28 * 0.705, 1e-12);
  Controller c(other, theirs);  // a valid configuration
  EXPECT_EQ(c.preview().config().step_height, 0.05);
}

// A step that closes the feet by max_step_turn (0.75 rad) needs half of it from each hip with the
// pelvis between the feet. The HRP-2-like hips turn a foot in by 0.52 rad: the pelvis' yaw stays
// free. The TALOS-like ones by 0.35 rad: its pelvis is held to the feet's heading.
TEST(ControllerConfigForARobot, HoldsThePelvisYawWhenTheHipsCannotTakeATurningStep) {
  const ControllerConfig hrp(hrp2());
  EXPECT_EQ(hrp.hierarchy.at("pelvis_orientation").params.at("axes"),
            TaskParams({"roll", "pitch"}));
  EXPECT_FALSE(hrp.hierarchy.at("pelvis_orientation").params.contains("reference"));
  const robot::Model talos = robot::Model::load(POISE_TALOSLIKE_DESCRIPTION);
  ASSERT_LT(talos.walking().hip_turn_in, 0.5 * hrp.preview.max_step_turn);
  const ControllerConfig theirs(talos);
  const TaskParams& pelvis = theirs.hierarchy.at("pelvis_orientation").params;
  EXPECT_EQ(pelvis.at("axes"), TaskParams({"roll", "pitch", "yaw"}));
  EXPECT_EQ(pelvis.at("reference"), "heading");
  // The paper's controller has no pelvis task to change.
  EXPECT_EQ(ControllerConfig::paper(talos).hierarchy.find("pelvis_orientation"), nullptr);
  Controller c(talos, theirs);  // a valid configuration
}

}  // namespace
}  // namespace poise::wbc
