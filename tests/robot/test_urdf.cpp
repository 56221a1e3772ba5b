// The TALOS-like robot is shipped as a URDF (models/taloslike/taloslike.urdf) completed by its
// description: the model Poise builds from it equals the MJCF its generator writes from the same
// data (POISE_TALOSLIKE_MJCF, generated into the build tree), and every missing piece of a URDF
// is an error naming the file, the field and what is expected.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "poise/robot/description.hpp"
#include "poise/robot/model.hpp"

namespace poise::robot {
namespace {

namespace fs = std::filesystem;

const fs::path kUrdfDescription = POISE_TALOSLIKE_DESCRIPTION;
const fs::path kUrdf = fs::path(POISE_TALOSLIKE_DESCRIPTION).parent_path() / "taloslike.urdf";
const fs::path kMjcf = POISE_TALOSLIKE_MJCF;

constexpr double kTight = 1e-12;

Eigen::Matrix3d body_inertia(const mjModel* m, int b) {
  mjtNum mat[9];
  mju_quat2Mat(mat, m->body_iquat + 4 * b);
  const Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(mat);
  const Eigen::Vector3d d(m->body_inertia[3 * b], m->body_inertia[3 * b + 1],
                          m->body_inertia[3 * b + 2]);
  return R * d.asDiagonal() * R.transpose();
}

Eigen::MatrixXd mass_matrix(const mjModel* m, const Eigen::VectorXd& q) {
  mjData* d = mj_makeData(m);
  for (int i = 0; i < m->nq; ++i)
    d->qpos[i] = q[i];
  mj_forward(m, d);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M(m->nv, m->nv);
  mj_fullM(m, M.data(), d->qM);
  mj_deleteData(d);
  return M;
}

std::vector<Eigen::Vector3d> site_positions(const Model& model) {
  const mjModel* m = model.mj();
  mjData* d = mj_makeData(m);
  const Eigen::VectorXd q = model.standing_q();
  for (int i = 0; i < m->nq; ++i)
    d->qpos[i] = q[i];
  mj_kinematics(m, d);
  std::vector<Eigen::Vector3d> out;
  for (Site s : kAllSites)
    out.emplace_back(Eigen::Map<const Eigen::Vector3d>(d->site_xpos + 3 * model.site_id(s)));
  mj_deleteData(d);
  return out;
}

TEST(UrdfRobot, EqualsTheMjcfOfTheSameRobot) {
  const Model urdf = Model::load(kUrdfDescription.string());
  const Model mjcf = Model::load(kMjcf.string());
  const mjModel* a = urdf.mj();
  const mjModel* b = mjcf.mj();
  ASSERT_EQ(a->nq, b->nq);
  ASSERT_EQ(a->nv, b->nv);
  ASSERT_EQ(a->nu, b->nu);
  ASSERT_EQ(a->nbody, b->nbody);
  ASSERT_EQ(a->njnt, b->njnt);
  EXPECT_EQ(a->nq, 37);
  EXPECT_EQ(a->nu, 30);
  EXPECT_NEAR(urdf.mass(), mjcf.mass(), kTight);
  EXPECT_NEAR(urdf.mass(), 95.0, 0.05);  // README.md: 95 kg (95.01, the parts summed)
  EXPECT_EQ(a->opt.timestep, b->opt.timestep);
  for (int i = 0; i < b->nbody; ++i) {
    SCOPED_TRACE(mj_id2name(b, mjOBJ_BODY, i) ? mj_id2name(b, mjOBJ_BODY, i) : "world");
    if (i > 0) {
      EXPECT_STREQ(mj_id2name(a, mjOBJ_BODY, i), mj_id2name(b, mjOBJ_BODY, i));
    }
    EXPECT_EQ(a->body_parentid[i], b->body_parentid[i]);
    EXPECT_NEAR(a->body_mass[i], b->body_mass[i], kTight);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a->body_pos[3 * i + k], b->body_pos[3 * i + k], kTight);
      EXPECT_NEAR(a->body_ipos[3 * i + k], b->body_ipos[3 * i + k], kTight);
    }
    EXPECT_LE((body_inertia(a, i) - body_inertia(b, i)).cwiseAbs().maxCoeff(), kTight);
  }
  // Dof order, ranges, axes, armature, motors.
  EXPECT_EQ(urdf.actuated_joint_names(), mjcf.actuated_joint_names());
  EXPECT_LE((urdf.q_min() - mjcf.q_min()).cwiseAbs().maxCoeff(), kTight);
  EXPECT_LE((urdf.q_max() - mjcf.q_max()).cwiseAbs().maxCoeff(), kTight);
  EXPECT_EQ(urdf.tau_max(), mjcf.tau_max());
  for (int j = 0; j < b->njnt; ++j) {
    EXPECT_EQ(a->jnt_type[j], b->jnt_type[j]);
    EXPECT_EQ(a->jnt_bodyid[j], b->jnt_bodyid[j]);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(a->jnt_axis[3 * j + k], b->jnt_axis[3 * j + k], kTight);
  }
  for (int v = 0; v < b->nv; ++v) {
    EXPECT_NEAR(a->dof_armature[v], b->dof_armature[v], kTight) << "dof " << v;
    EXPECT_EQ(a->dof_damping[v], 0.0);
  }
  // The standing keyframe and the six sites in it.
  EXPECT_EQ(urdf.standing_keyframe(), "half_sitting");
  EXPECT_LE((urdf.standing_q() - mjcf.standing_q()).cwiseAbs().maxCoeff(), 1e-12);
  const auto pa = site_positions(urdf), pb = site_positions(mjcf);
  for (std::size_t s = 0; s < pa.size(); ++s)
    EXPECT_LE((pa[s] - pb[s]).cwiseAbs().maxCoeff(), 1e-12) << site_role_name(kAllSites[s]);
  // The same dynamics: the mass matrix in the keyframe (armature included).
  const Eigen::MatrixXd Ma = mass_matrix(a, urdf.standing_q());
  const Eigen::MatrixXd Mb = mass_matrix(b, mjcf.standing_q());
  EXPECT_LE((Ma - Mb).cwiseAbs().maxCoeff(), 1e-10);
  // The soles, the walking geometry and the joint groups derived from them.
  EXPECT_EQ(urdf.sole_half_size(), mjcf.sole_half_size());
  EXPECT_NEAR(urdf.walking().com_height, mjcf.walking().com_height, 1e-12);
  EXPECT_NEAR(urdf.walking().leg_length, mjcf.walking().leg_length, 1e-12);
  EXPECT_NEAR(urdf.walking().stance_width, mjcf.walking().stance_width, 1e-12);
  EXPECT_NEAR(urdf.walking().arm_length, mjcf.walking().arm_length, 1e-12);
  for (std::string_view g : kJointGroups)
    EXPECT_EQ(urdf.joint_group(g), mjcf.joint_group(g)) << g;
  // Geoms: the same boxes and spheres; the MJCF's capsules are the URDF's cylinders (URDF has
  // no capsule) of the same radius. Contact: the robot against the floor only. Colours: the
  // URDF's visual materials, which MuJoCo gives the collision shapes.
  ASSERT_EQ(a->ngeom, b->ngeom);
  for (int g = 0; g < b->ngeom; ++g) {
    SCOPED_TRACE("geom " + std::to_string(g));
    EXPECT_EQ(a->geom_bodyid[g], b->geom_bodyid[g]);
    EXPECT_STREQ(mj_id2name(a, mjOBJ_GEOM, g), mj_id2name(b, mjOBJ_GEOM, g));  // the URDF's
    EXPECT_EQ(a->geom_contype[g], b->geom_contype[g]);
    EXPECT_EQ(a->geom_conaffinity[g], b->geom_conaffinity[g]);
    for (int k = 0; k < 4; ++k)
      EXPECT_EQ(a->geom_rgba[4 * g + k], b->geom_rgba[4 * g + k]);  // the URDF's visual colours
    if (b->geom_type[g] == mjGEOM_CAPSULE) {
      EXPECT_EQ(a->geom_type[g], mjGEOM_CYLINDER);
      EXPECT_NEAR(a->geom_size[3 * g], b->geom_size[3 * g], kTight);
      continue;
    }
    EXPECT_EQ(a->geom_type[g], b->geom_type[g]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a->geom_pos[3 * g + k], b->geom_pos[3 * g + k], kTight);
      if (b->geom_type[g] != mjGEOM_PLANE) {
        EXPECT_NEAR(a->geom_size[3 * g + k], b->geom_size[3 * g + k], kTight);
      }
    }
  }
}

TEST(UrdfRobot, CheckFindsNothingToFix) {
  const auto items = check_robot(kUrdfDescription);
  std::string text;
  for (const CheckItem& i : items)
    text += i.what + " -> " + i.fix + "\n";
  EXPECT_TRUE(items.empty()) << text;
}

// --- Errors: the shipped URDF and description, each broken in one way. ---

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / ("poise_urdf_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The shipped robot in a folder of its own, its URDF and description edited by `edit_urdf` and
// `edit_description` (regex replacements); returns the description's path.
fs::path broken(const std::string& name, const std::string& urdf_from, const std::string& urdf_to,
                const std::string& yaml_from, const std::string& yaml_to) {
  const fs::path dir = scratch(name);
  std::string urdf = read(kUrdf), yaml = read(kUrdfDescription);
  if (!urdf_from.empty())
    urdf = std::regex_replace(urdf, std::regex(urdf_from), urdf_to,
                              std::regex_constants::format_first_only);
  if (!yaml_from.empty())
    yaml = std::regex_replace(yaml, std::regex(yaml_from), yaml_to);
  std::ofstream(dir / "taloslike.urdf") << urdf;
  std::ofstream(dir / "robot.yaml") << yaml;
  return dir / "robot.yaml";
}

void expect_load_error(const fs::path& description, const std::vector<std::string>& parts) {
  try {
    Model::load(description.string());
    ADD_FAILURE() << "loaded " << description;
  } catch (const std::invalid_argument& e) {
    for (const std::string& part : parts)
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "'" << part << "' not in: " << e.what();
  }
}

TEST(UrdfRobot, AJointWithoutEffortIsNamedWithItsLine) {
  // The knee's <limit> without effort (line 87 of the shipped file).
  const fs::path d =
      broken("no_effort", R"((lower="0" upper="2.61[0-9]*") effort="300")", "$1", "", "");
  expect_load_error(d, {"taloslike.urdf:87: joint 'right_knee': <limit effort>",
                        "expected the joint's torque limit (N·m, > 0", "it has none"});
  const fs::path bad = broken("bad_effort", R"(effort="300")", R"(effort="-3")", "", "");
  expect_load_error(bad, {"joint 'right_knee': <limit effort>", "got '-3'"});
}

TEST(UrdfRobot, AMissingKeyframeIsNamed) {
  const fs::path d = broken("no_keyframe", "", "", R"(keyframe_joints:\n(  .*\n)*)", "");
  expect_load_error(d,
                    {"robot.yaml: keyframe_joints: missing: a URDF has no keyframes", "degrees"});
  const fs::path unknown =
      broken("keyframe_joint", "", "", "  right_knee: 49.2", "  right_kneee: 49.2");
  expect_load_error(unknown, {"robot.yaml:",
                              "keyframe_joints.right_kneee: the URDF has no "
                              "joint 'right_kneee'"});
  const fs::path nan = broken("keyframe_nan", "", "", "right_knee: 49.2", "right_knee: bent");
  expect_load_error(nan, {"keyframe_joints.right_knee", "expected", "degrees"});
}

TEST(UrdfRobot, ABadSiteBodyIsNamed) {
  const fs::path d = broken("site_body", "", "", "body: left_foot", "body: left_hoof");
  expect_load_error(d, {"robot.yaml:", "sites.left_sole.body: the URDF has no link 'left_hoof'",
                        "expected one of its links: waist,"});
  const fs::path named = broken("site_name", "", "", R"(  head: \{body: head.*\})", "  head: eye");
  expect_load_error(named, {"sites.head: a URDF has no sites: expected {body: LINK, offset"});
}

TEST(UrdfRobot, ArmatureByGroupOrJointAndItsErrors) {
  const Model model = Model::load(kUrdfDescription.string());
  const mjModel* m = model.mj();
  EXPECT_EQ(m->dof_armature[6 + model.actuated_index("right_knee")], 0.2);
  EXPECT_EQ(m->dof_armature[6 + model.actuated_index("head_yaw")], 0.01);
  EXPECT_EQ(m->dof_armature[6 + model.actuated_index("left_hand")], 0.005);
  const fs::path none = broken("no_armature", "", "", R"(armature:\n(  .*\n?)*)", "");
  const Model bare = Model::load(none.string());
  for (int v = 0; v < bare.mj()->nv; ++v)
    EXPECT_EQ(bare.mj()->dof_armature[v], 0.0);
  expect_load_error(broken("armature_key", "", "", "  neck: 0.01", "  tail: 0.01"),
                    {"robot.yaml:", "armature.tail",
                     "a joint group (legs, arms, torso, neck) "
                     "or an actuated joint"});
  expect_load_error(broken("armature_value", "", "", "  neck: 0.01", "  neck: -1"),
                    {"armature.neck", "expected"});
}

TEST(UrdfRobot, CheckListsEachMissingPiece) {
  // No effort on a joint, no keyframe, a bad site body: three fatal items, each with its fix.
  const fs::path d = broken("check_all", R"((lower="0" upper="2.61[0-9]*") effort="300")", "$1",
                            R"(keyframe_joints:\n(  .*\n)*)", "");
  std::string yaml = read(d);
  yaml = std::regex_replace(yaml, std::regex("body: left_foot"), "body: left_hoof");
  std::ofstream(d) << yaml;
  const auto items = check_robot(d);
  std::string text;
  for (const CheckItem& i : items)
    text += i.what + " -> " + i.fix + "\n";
  ASSERT_EQ(items.size(), 3u) << text;
  for (const CheckItem& i : items) {
    EXPECT_TRUE(i.fatal) << text;
    EXPECT_FALSE(i.fix.empty()) << text;
  }
  EXPECT_NE(text.find("<limit effort>"), std::string::npos) << text;
  EXPECT_NE(text.find("keyframe_joints: missing"), std::string::npos) << text;
  EXPECT_NE(text.find("no link 'left_hoof'"), std::string::npos) << text;
}

TEST(UrdfRobot, AFixedLinkStaysABodyASiteCanName) {
  // A massless frame link on the left foot, fixed at the sole's centre: it stays a body
  // (fusestatic="false"), and the left sole's site named as that link with no offset is the
  // same point as the shipped one.
  const fs::path d = broken("fixed_link", "</robot>",
                            "  <link name=\"left_sole_frame\"/>\n"
                            "  <joint name=\"left_sole_fixed\" type=\"fixed\">\n"
                            "    <parent link=\"left_foot\"/><child link=\"left_sole_frame\"/>\n"
                            "    <origin xyz=\"0 0 -0.107\" rpy=\"0 0 0\"/>\n"
                            "  </joint>\n</robot>",
                            R"(left_sole: \{body: left_foot, offset: \[0, 0, -0.107\]\})",
                            "left_sole: {body: left_sole_frame}");
  // The sole box is the foot's, not the frame link's: the sole's size is given.
  std::string yaml = read(d);
  yaml = std::regex_replace(yaml, std::regex("\nsites:"),
                            "\nsoles: {left: {size: [0.21, 0.13]}}\nsites:");
  std::ofstream(d) << yaml;
  const Model framed = Model::load(d.string());
  const Model shipped = Model::load(kUrdfDescription.string());
  EXPECT_EQ(framed.mj()->nbody, shipped.mj()->nbody + 1);
  EXPECT_EQ(framed.nv(), shipped.nv());
  EXPECT_STREQ(mj_id2name(framed.mj(), mjOBJ_BODY, framed.sole_body_id(Site::kLeftSole)),
               "left_sole_frame");
  const auto a = site_positions(framed), b = site_positions(shipped);
  for (std::size_t s = 0; s < a.size(); ++s)
    EXPECT_LE((a[s] - b[s]).cwiseAbs().maxCoeff(), 1e-12) << site_role_name(kAllSites[s]);
  EXPECT_NEAR(framed.mass(), shipped.mass(), 1e-12);
}

TEST(UrdfRobot, AContinuousJointIsUnlimitedWithItsMotor) {
  const fs::path d = broken("continuous", R"(<joint name="right_hand" type="revolute">)",
                            R"(<joint name="right_hand" type="continuous">)", "", "");
  const Model model = Model::load(d.string());
  const int i = model.actuated_index("right_hand");
  EXPECT_EQ(model.q_min()[i], -INFINITY);
  EXPECT_EQ(model.q_max()[i], INFINITY);
  EXPECT_EQ(model.tau_max()[i], 20.0);
  EXPECT_EQ(model.actuated_joint_names(),
            Model::load(kUrdfDescription.string()).actuated_joint_names());
}

TEST(UrdfRobot, KeyframeJointsAreForAUrdfOnly) {
  const fs::path dir = scratch("mjcf_keyframe_joints");
  std::ofstream(dir / "robot.yaml")
      << "model: " << POISE_HRP2LIKE_MODEL << "\nkeyframe_joints: {right_knee: 40}\n";
  expect_load_error(dir / "robot.yaml", {"robot.yaml:2: keyframe_joints: only for a URDF model",
                                         "expected the standing keyframe as a <key> of the MJCF"});
}

TEST(UrdfRobot, LoadingLeavesNoTemporaryFile) {
  auto count = [] {
    int n = 0;
    for (const auto& entry : fs::directory_iterator(fs::temp_directory_path())) {
      if (entry.path().filename().string().rfind("poise-urdf-", 0) == 0)
        ++n;
    }
    return n;
  };
  const int before = count();
  const Model model = Model::load(kUrdfDescription.string());
  EXPECT_EQ(count(), before);
  // Nor a file beside the URDF (the completed MJCF is loaded from memory).
  EXPECT_FALSE(fs::exists(kUrdf.parent_path() / "taloslike.poise.xml"));
}

}  // namespace
}  // namespace poise::robot
