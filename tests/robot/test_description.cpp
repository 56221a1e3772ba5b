// Robot descriptions (robot.yaml): the shipped one gives the library's walking numbers, the
// derivation from the model, the joint groups, every bad field's error, and `check_robot` on
// small broken models.
#include <gtest/gtest.h>

#include <numbers>

#include <filesystem>
#include <fstream>
#include <string>

#include "poise/robot/description.hpp"
#include "poise/robot/model.hpp"
#include "poise/walk/gait.hpp"
#include "poise/walk/preview.hpp"

namespace poise::robot {
namespace {

namespace fs = std::filesystem;

const fs::path kModel = POISE_HRP2LIKE_MODEL;
const fs::path kDescription = fs::path(POISE_HRP2LIKE_MODEL).parent_path() / "robot.yaml";

// A folder of its own per test (a robot.yaml in it is only ever the test's).
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / ("poise_description_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

fs::path write(const fs::path& file, const std::string& text) {
  std::ofstream(file) << text;
  return file;
}

// A description of the HRP-2-like model with `extra` appended (YAML lines).
fs::path hrp2_description(const fs::path& dir, const std::string& extra) {
  return write(dir / "robot.yaml", "model: " + kModel.string() + "\n" + extra);
}

TEST(RobotDescription, ShippedOneGivesTheLibraryWalkingNumbers) {
  const Model model = Model::load(kDescription.string());
  EXPECT_EQ(model.description().file, fs::weakly_canonical(kDescription));
  EXPECT_EQ(model.description().name, "hrp2like");
  EXPECT_EQ(model.standing_keyframe(), "half_sitting");
  const Walking& w = model.walking();
  EXPECT_TRUE(w.derived.empty());
  // The library's defaults (walk::PreviewConfig, walk::GaitConfig) are this robot's numbers.
  const walk::PreviewConfig p;
  const walk::GaitConfig g;
  EXPECT_EQ(w.step_length_range, p.step_x_range);
  EXPECT_EQ(w.step_width_range, p.step_lateral_range);
  EXPECT_EQ(w.recovery_step_length_range, p.recovery_step_x_range);
  EXPECT_EQ(w.recovery_step_width_range, p.recovery_step_lateral_range);
  EXPECT_EQ(w.step_height, p.step_height);
  EXPECT_EQ(w.com_height, p.com_height);
  EXPECT_EQ(w.cop_half_size, p.cop_half_size);
  EXPECT_EQ(w.double_support, g.transitional_double_support);
  EXPECT_NEAR(w.step_duration, g.single_support + g.transitional_double_support, 1e-12);
  EXPECT_EQ(model.sole_half_size(), p.sole_half_size);
  EXPECT_EQ(model.fall_height(), 0.4);
}

TEST(RobotDescription, BareModelFileGetsTheDescriptionBesideIt) {
  const Model bare = Model::load(kModel.string());
  EXPECT_EQ(bare.description().file, fs::weakly_canonical(kDescription));
  EXPECT_TRUE(bare.walking().derived.empty());
  // A copy of the model elsewhere has no description: default roles, everything derived.
  const fs::path dir = scratch("bare");
  fs::copy_file(kModel, dir / "copy.xml");
  const Model copy = Model::load((dir / "copy.xml").string());
  EXPECT_TRUE(copy.description().file.empty());
  EXPECT_EQ(copy.walking().derived.size(), walking_keys().size());
  // A robot.yaml beside it that names another model is not its description.
  hrp2_description(dir, "");
  EXPECT_TRUE(Model::load((dir / "copy.xml").string()).description().file.empty());
}

TEST(RobotDescription, WalkingGeometryDerivedFromTheModel) {
  const fs::path dir = scratch("derived");
  const Model model = Model::load(hrp2_description(dir, "").string());
  const Walking& w = model.walking();
  EXPECT_EQ(w.derived.size(), walking_keys().size());
  for (const std::string& key : walking_keys())
    EXPECT_TRUE(w.is_derived(key)) << key;
  // Measured in half-sitting: feet 2 x 0.095 apart, the leg 0.3 + 0.3 + 0.105, the CoM 0.8107 m
  // above the soles (models/hrp2like/README.md).
  EXPECT_NEAR(w.standing_stance_width, 0.19, 1e-9);
  EXPECT_NEAR(w.leg_length, 0.705, 1e-9);
  EXPECT_NEAR(w.arm_length, 0.25 + 0.25 + 0.10, 1e-9);  // shoulder to the hand site
  EXPECT_NEAR(w.standing_com_height, 0.8107, 5e-4);
  EXPECT_NEAR(w.stance_width, 0.19, 1e-9);
  EXPECT_NEAR(w.step_width_range[0], 0.19, 1e-9);  // the stance, wider than sole + clearance
  EXPECT_NEAR(w.step_width_range[1], 0.19 + 0.15 * 0.705, 1e-9);
  EXPECT_NEAR(w.step_length_range[1], 0.28 * 0.705, 1e-9);
  EXPECT_NEAR(w.step_height, 0.0705, 1e-9);
  EXPECT_NEAR(w.step_duration, 0.8, 1e-9);  // 0.7 s single support at h = 0.81 m
  EXPECT_NEAR(w.cop_half_size.x(), 0.0686, 1e-9);
  EXPECT_NEAR(w.cop_half_size.y(), 0.029, 1e-9);
  EXPECT_NEAR(model.fall_height(), 0.6 * 0.648702, 1e-5);
  // The hip yaws turn a foot in by 30 degrees (each toe towards the other; out by 45).
  EXPECT_NEAR(w.hip_turn_in, 30.0 * std::numbers::pi / 180.0, 1e-9);
  // A given value wins; the others stay derived.
  const Model some = Model::load(
      hrp2_description(dir, "walking: {step_height: 0.05, stance_width: 0.2}\n").string());
  EXPECT_EQ(some.walking().step_height, 0.05);
  EXPECT_FALSE(some.walking().is_derived("step_height"));
  EXPECT_NEAR(some.walking().step_width_range[0], 0.2, 1e-12);  // from the given stance
  EXPECT_TRUE(some.walking().is_derived("step_width_range"));
}

TEST(RobotDescription, DeriveWalkingScalesWithTheLegAndTheSole) {
  // A robot half the size: steps half as long, the duration by sqrt(h/g), a narrow stance
  // widened to keep the soles apart.
  const Walking w = derive_walking({}, 0.08, 0.35, 0.4, Eigen::Vector2d(0.06, 0.04), 9.81);
  EXPECT_NEAR(w.step_width_range[0], 2 * 0.04 + 0.02, 1e-12);
  EXPECT_NEAR(w.step_length_range[1], 0.28 * 0.35, 1e-12);
  EXPECT_NEAR(w.step_duration, 0.6, 1e-9);              // 2.44 sqrt(0.4 / 9.81) = 0.49 -> 0.5 + 0.1
  EXPECT_NEAR(w.cop_half_size.x(), 0.4 * 0.06, 1e-12);  // 40 % of the sole at least
  EXPECT_GT(w.recovery_step_width_range[1], w.step_width_range[1]);
}

std::string list(const std::vector<CheckItem>& items);  // below

TEST(RobotDescription, ARoleGivenAsABodyAndAnOffsetIsThatPoint) {
  // The torso and the right hand as bodies with offsets: the same points as the model's sites.
  const fs::path dir = scratch("body_sites");
  const Model sites = Model::load(kDescription.string());
  const Model bodies = Model::load(
      hrp2_description(dir,
                       "sites:\n  torso: {body: chest}\n"
                       "  right_hand: {body: right_wrist_pitch_link, offset: [0, 0, -0.1]}\n")
          .string());
  EXPECT_EQ(bodies.site_name(Site::kTorso), "poise_torso");
  EXPECT_EQ(bodies.site_name(Site::kRightHand), "poise_right_hand");
  for (Site s : {Site::kTorso, Site::kRightHand}) {
    const mjModel* a = sites.mj();
    const mjModel* b = bodies.mj();
    const int ia = sites.site_id(s), ib = bodies.site_id(s);
    EXPECT_EQ(a->site_bodyid[ia], b->site_bodyid[ib]);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(a->site_pos[3 * ia + k], b->site_pos[3 * ib + k], 1e-12);
  }
  EXPECT_EQ(bodies.nv(), sites.nv());
  EXPECT_EQ(bodies.mass(), sites.mass());
  EXPECT_TRUE(check_robot(dir / "robot.yaml").empty()) << list(check_robot(dir / "robot.yaml"));
}

TEST(RobotDescription, JointGroupsDerivedFromTheTreeAreTheShippedOnes) {
  const Model given = Model::load(kDescription.string());
  const fs::path dir = scratch("groups");
  const Model derived = Model::load(hrp2_description(dir, "").string());
  for (std::string_view g : kJointGroups) {
    EXPECT_FALSE(given.joint_group_derived(g)) << g;
    EXPECT_TRUE(derived.joint_group_derived(g)) << g;
    EXPECT_EQ(given.joint_group(g), derived.joint_group(g)) << g;
  }
  EXPECT_EQ(derived.joint_group("legs").size(), 12u);
  EXPECT_EQ(derived.joint_group("arms").size(), 12u);  // the grippers are in no group
  EXPECT_EQ(derived.joint_group("torso").size(), 2u);
  EXPECT_EQ(derived.joint_group("neck").size(), 2u);
  EXPECT_THROW(derived.joint_group("tail"), std::invalid_argument);
  // A group given moves its joints out of the derived ones.
  const Model moved =
      Model::load(hrp2_description(dir, "joint_groups: {neck: [chest_yaw]}\n").string());
  EXPECT_EQ(moved.joint_group("neck").size(), 1u);
  EXPECT_EQ(moved.joint_group("torso").size(), 1u);
}

// Loading `extra` fails with a message naming the file, the line, the field and `expected`.
void expect_error(const std::string& name, const std::string& extra, const std::string& field,
                  const std::string& expected, int line = 0) {
  const fs::path dir = scratch(name);
  const fs::path file = hrp2_description(dir, extra);
  try {
    Model::load(file.string());
    ADD_FAILURE() << name << ": expected an error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << name << ": " << what;
    EXPECT_NE(what.find(field), std::string::npos) << name << ": " << what;
    EXPECT_NE(what.find(expected), std::string::npos) << name << ": " << what;
    if (line > 0) {
      EXPECT_NE(what.find(":" + std::to_string(line) + ":"), std::string::npos) << what;
    }
  }
}

TEST(RobotDescription, EveryBadFieldIsNamed) {
  expect_error("unknown_key", "wheels: 4\n", "wheels", "valid keys", 2);
  expect_error("bad_site", "sites: {right_hand: no_such_site}\n", "sites.right_hand",
               "has no site 'no_such_site'", 2);
  expect_error("body_unknown", "sites:\n  torso: {body: no_such_body, offset: [0, 0, 0.1]}\n",
               "sites.torso", "has no <body name=\"no_such_body\">", 3);
  expect_error("body_offset_size", "sites: {torso: {body: chest, offset: [0, 0]}}\n",
               "sites.torso.offset", "[x, y, z]");
  expect_error("body_missing", "sites: {torso: {offset: [0, 0, 0.1]}}\n", "sites.torso.body",
               "missing; expected the name of a body of the model", 2);
  expect_error("unknown_role", "sites: {tail: x}\n", "sites.tail", "valid keys");
  expect_error("sole_both", "soles: {left: {geom: left_sole, size: [0.2, 0.1]}}\n", "soles.left",
               "either geom");
  expect_error("sole_not_box", "soles: {left: {geom: left_thigh}}\n", "soles.left.geom",
               "is not a box");
  expect_error("sole_unknown", "soles: {left: {geom: nope}}\n", "soles.left.geom",
               "has no geom 'nope'");
  expect_error("sole_size", "soles: {left: {size: [0.2, -1]}}\n", "soles.left.size", "both > 0");
  expect_error("keyframe", "keyframe: crouch\n", "keyframe", "its keyframes: half_sitting", 2);
  expect_error("group_joint", "joint_groups: {arms: [left_elbow, tail_wag]}\n",
               "joint_groups.arms[1]", "no actuated joint 'tail_wag'");
  expect_error("group_twice", "joint_groups: {arms: [left_elbow], legs: [left_elbow]}\n",
               "joint_groups.legs[0]", "already in joint_groups.arms[0]");
  expect_error("group_name", "joint_groups: {tail: [left_elbow]}\n", "joint_groups.tail",
               "valid keys");
  expect_error("range_inverted", "walking:\n  step_length_range: [0.2, -0.2]\n",
               "walking.step_length_range", "min < max", 3);
  expect_error("width_negative", "walking: {step_width_range: [-0.1, 0.3]}\n",
               "walking.step_width_range", "0 <= min");
  expect_error("recovery",
               "walking: {step_width_range: [0.19, 0.3], "
               "recovery_step_width_range: [0.19, 0.25]}\n",
               "walking.recovery_step_width_range", "containing walking.step_width_range");
  expect_error("duration", "walking: {step_duration: 0.1, double_support: 0.1}\n",
               "walking.step_duration", "longer than walking.double_support");
  expect_error("height", "walking: {step_height: 0}\n", "walking.step_height", "a positive number");
  expect_error("cop", "walking: {cop_half_size: [0.05]}\n", "walking.cop_half_size",
               "[half length, half width]");
  expect_error("walking_key", "walking: {step_lenght_range: [0, 1]}\n", "walking.step_lenght_range",
               "valid keys");
  expect_error("fall", "fall_height: -1\n", "fall_height", "a positive number");
  // yaml-cpp keeps the first of two equal keys and drops the second without a word.
  expect_error("twice", "walking: {step_height: 0.05}\nwalking: {step_height: 0.09}\n", "walking",
               "key 'walking' given twice (first at line 2)", 3);
  expect_error("twice_nested", "walking: {step_height: 0.05, step_height: 0.09}\n",
               "walking.step_height", "given twice", 2);
  // The model key itself.
  const fs::path dir = scratch("model_key");
  for (const auto& [text, expected] : std::vector<std::pair<std::string, std::string>>{
           {"name: x\n", "model: missing"},
           {"model: [a, b]\n", "expected a model file path"},
           {"model: robot.yaml\n", "not another description"},
           {"model: none.xml\n", "no such model file"}}) {
    const fs::path file = write(dir / "robot.yaml", text);
    try {
      Model::load(file.string());
      ADD_FAILURE() << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(Model::load((dir / "absent.yaml").string()), std::runtime_error);
  write(dir / "bad.yaml", "model: [unclosed\n");
  EXPECT_THROW(Model::load((dir / "bad.yaml").string()), std::invalid_argument);
}

// A small biped that Model::load accepts: a pelvis, one hip pitch per leg, a foot with a box
// sole and its site, hand, torso and head sites on the pelvis. The options break one thing.
struct Biped {
  double gear = 1.0;
  std::string sole_type = "box";
  double root_z = 0.55;  // soles on the floor at 0.55
  std::string head_site = "head";
  double foot_pitch = 0.0;  // rad in the keyframe, both hips
  std::string text() const {
    auto leg = [&](const std::string& side, double y) {
      return "<body name='" + side + "_leg' pos='0 " + std::to_string(y) + " 0'><joint name='" +
             side +
             "_hip' axis='0 1 0' range='-1 1'/>"
             "<geom type='capsule' fromto='0 0 0 0 0 -0.45' size='0.03' mass='2'/>"
             "<body name='" +
             side +
             "_foot' pos='0 0 -0.5'>"
             "<geom name='" +
             side + "_sole' type='" + sole_type +
             "' size='0.08 0.04 0.01' pos='0 0 -0.04' mass='0.5'/>"
             "<site name='" +
             side + "_sole' pos='0 0 -0.05'/></body></body>";
    };
    const std::string key = std::to_string(foot_pitch);
    return "<mujoco><compiler autolimits='true'/><option timestep='0.001'/><worldbody>"
           "<geom type='plane' size='5 5 0.1'/>"
           "<body name='pelvis' pos='0 0 " +
           std::to_string(root_z) +
           "'><freejoint/>"
           "<geom type='box' size='0.1 0.12 0.1' pos='0 0 0.1' mass='10'/>"
           "<site name='torso' pos='0 0 0.2'/><site name='" +
           head_site +
           "' pos='0 0 0.4'/>"
           "<site name='right_hand' pos='0 -0.2 0.1'/><site name='left_hand' pos='0 0.2 0.1'/>" +
           leg("right", -0.08) + leg("left", 0.08) +
           "</body></worldbody><actuator>"
           "<motor joint='right_hip' gear='" +
           std::to_string(gear) +
           "' ctrlrange='-50 50'/>"
           "<motor joint='left_hip' gear='1' ctrlrange='-50 50'/></actuator>"
           "<keyframe><key name='stand' qpos='0 0 " +
           std::to_string(root_z) + " 1 0 0 0 " + key + " " + key + "'/></keyframe></mujoco>";
  }
};

std::vector<CheckItem> check(const std::string& name, const Biped& biped) {
  const fs::path dir = scratch(name);
  return check_robot(write(dir / "biped.xml", biped.text()));
}

bool finds(const std::vector<CheckItem>& items, const std::string& what, const std::string& fix,
           bool fatal) {
  for (const CheckItem& item : items) {
    if (item.what.find(what) != std::string::npos && item.fix.find(fix) != std::string::npos &&
        item.fatal == fatal)
      return true;
  }
  return false;
}

std::string list(const std::vector<CheckItem>& items) {
  std::string out;
  for (const CheckItem& item : items)
    out += (item.fatal ? "error: " : "warning: ") + item.what + " | " + item.fix + "\n";
  return out;
}

TEST(RobotCheck, ShippedRobotAndAGoodBipedHaveNoProblem) {
  EXPECT_TRUE(check_robot(kDescription).empty()) << list(check_robot(kDescription));
  const auto good = check("good", Biped{});
  EXPECT_TRUE(good.empty()) << list(good);
}

TEST(RobotCheck, EachBrokenThingIsListedWithItsFix) {
  Biped gear;
  gear.gear = 50.0;
  const auto g = check("gear", gear);
  EXPECT_TRUE(finds(g, "'right_hip' is not a gear-1 motor (gear 50)", "gear=\"1\"", true))
      << list(g);

  Biped sphere;
  sphere.sole_type = "sphere";
  const auto s = check("sole", sphere);
  EXPECT_TRUE(finds(s, "sole site 'right_sole' is not at the centre of the bottom face of a box",
                    "size: [length, width]", true))
      << list(s);

  Biped no_head;
  no_head.head_site = "skull";
  const auto h = check("site", no_head);
  EXPECT_TRUE(finds(h, "site 'head' (role head) is missing", "sites: {head: ...}", true))
      << list(h);

  Biped floating;
  floating.root_z = 0.6;  // keyframe 5 cm above the floor: the model body stays at 0.6 too
  const auto f = check("floating", floating);
  EXPECT_TRUE(finds(f, "is at z = 0.05 m, not on the ground", "qpos[2] to 0.55", false)) << list(f);

  Biped tilted;
  tilted.foot_pitch = 0.2;  // the hips pitch the feet with them
  const auto t = check("tilted", tilted);
  EXPECT_TRUE(finds(t, "left_sole is tilted by 11.46 deg", "flat", false)) << list(t);

  // Several problems at once are all listed.
  Biped both = gear;
  both.head_site = "skull";
  const auto b = check("both", both);
  EXPECT_TRUE(finds(b, "not a gear-1 motor", "", true) && finds(b, "role head", "", true))
      << list(b);
  // A bare URDF: what Poise cannot complete MuJoCo's import without (the description's sites
  // and keyframe), each with its fix; its joint has an effort, so no motor is missing.
  const fs::path urdf = write(scratch("urdf") / "r.urdf", R"(<robot name="r">
      <link name="base"><inertial><mass value="10"/><inertia ixx="0.1" ixy="0" ixz="0"
        iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
      <link name="leg"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0"
        iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <joint name="hip" type="revolute"><parent link="base"/><child link="leg"/>
        <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="50" velocity="5"/></joint>
    </robot>)");
  const auto u = check_robot(urdf);
  EXPECT_TRUE(finds(u, "sites.left_sole: a URDF has no sites: expected {body: LINK",
                    "a robot.yaml beside the URDF", true))
      << list(u);
  EXPECT_TRUE(
      finds(u, "keyframe_joints: missing: a URDF has no keyframes", "keyframe_joints", true))
      << list(u);
  EXPECT_EQ(u.size(), 7u) << list(u);  // six roles and the keyframe
  // A bad description is one item naming the field.
  const fs::path dir = scratch("check_description");
  const auto d = check_robot(hrp2_description(dir, "walking: {step_height: -1}\n"));
  ASSERT_EQ(d.size(), 1u) << list(d);
  EXPECT_NE(d[0].what.find("walking.step_height"), std::string::npos) << list(d);
  // A description whose given stance disagrees with the keyframe's feet.
  const auto w = check_robot(hrp2_description(dir, "walking: {stance_width: 0.25}\n"));
  EXPECT_TRUE(finds(w, "the keyframe's feet stand 0.19 m apart", "stance_width: 0.19", false))
      << list(w);
}

}  // namespace
}  // namespace poise::robot
