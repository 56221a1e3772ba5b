// Loading a URDF robot: MuJoCo 2.2.2 imports the links, joints, inertias and collision shapes,
// and nothing else a controlled humanoid needs. Poise completes the import from the URDF itself
// (the joints' <limit effort>) and the description (sites, the standing keyframe), writes the
// import back as MJCF (mj_saveLastXML), adds the rest to that text and loads it from memory.
#include <tinyxml2.h>

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "load.hpp"
#include "roles.hpp"

namespace poise::robot::detail {

namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

bool is_actuated_type(const std::string& type) {
  return type == "revolute" || type == "continuous" || type == "prismatic";
}

std::string text_of(const char* s) {
  return s ? std::string(s) : std::string();
}

// "<file>:<line>" of a URDF element.
std::string at(const Description& d, const XMLElement* e) {
  return d.model.string() + ":" + std::to_string(e->GetLineNum());
}

std::string numbers(const double* v, int n) {
  std::ostringstream out;
  out.precision(17);
  for (int i = 0; i < n; ++i)
    out << (i ? " " : "") << v[i];
  return out.str();
}

struct UrdfJoint {
  std::string name;
  std::string type;
  double effort = 0.0;
};

struct ParsedUrdf {
  std::vector<std::string> links;
  std::vector<UrdfJoint> joints;  // actuated ones (revolute, continuous, prismatic)
  std::vector<std::string> roots;
  // Per link, the names of the elements MuJoCo makes geoms of, in order (collisions, and visuals
  // unless discarded); MuJoCo 2.2.2 keeps none of them. Empty: unnamed or not unique.
  std::map<std::string, std::vector<std::string>> geom_names;
};

// Reads the URDF's links and joints; every problem found goes to `out` (fatal).
bool parse_urdf(const Description& d, XMLDocument& doc, ParsedUrdf& urdf,
                std::vector<CheckItem>& out) {
  const std::string path = d.model.string();
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    out.push_back({true, "robot model '" + path + "': cannot read the URDF: " + doc.ErrorStr(),
                   "fix the XML of the URDF"});
    return false;
  }
  const XMLElement* robot = doc.RootElement();
  if (robot == nullptr || std::strcmp(robot->Name(), "robot") != 0) {
    out.push_back({true,
                   "robot model '" + path + "': expected a URDF (root element <robot>), got <" +
                       (robot ? robot->Name() : "nothing") + ">",
                   "name a URDF (.urdf) or an MJCF (.xml) model in the description"});
    return false;
  }
  std::set<std::string> children;
  const XMLElement* mujoco = robot->FirstChildElement("mujoco");
  const XMLElement* compiler = mujoco ? mujoco->FirstChildElement("compiler") : nullptr;
  const bool visuals = compiler && compiler->BoolAttribute("discardvisual", true) == false;
  std::map<std::string, int> uses;
  for (const XMLElement* e = robot->FirstChildElement("link"); e;
       e = e->NextSiblingElement("link")) {
    const std::string link = text_of(e->Attribute("name"));
    urdf.links.push_back(link);
    std::vector<std::string>& names = urdf.geom_names[link];
    for (const XMLElement* g = e->FirstChildElement(); g; g = g->NextSiblingElement()) {
      if (std::strcmp(g->Name(), "collision") == 0 ||
          (visuals && std::strcmp(g->Name(), "visual") == 0)) {
        names.push_back(text_of(g->Attribute("name")));
        ++uses[names.back()];
      }
    }
  }
  for (auto& [link, names] : urdf.geom_names) {
    for (std::string& name : names) {
      if (uses[name] > 1 || name == "floor")  // MuJoCo rejects repeated names (the floor: ours)
        name.clear();
    }
  }
  for (const XMLElement* e = robot->FirstChildElement("joint"); e;
       e = e->NextSiblingElement("joint")) {
    const std::string name = text_of(e->Attribute("name"));
    const std::string type = text_of(e->Attribute("type"));
    if (const XMLElement* child = e->FirstChildElement("child"))
      children.insert(text_of(child->Attribute("link")));
    if (type == "floating" || type == "planar") {
      out.push_back({true,
                     at(d, e) + ": joint '" + name + "' is " + type +
                         ": only the root link floats (Poise gives it the free joint)",
                     "make joint '" + name + "' revolute, prismatic or fixed"});
      continue;
    }
    if (!is_actuated_type(type))
      continue;
    UrdfJoint joint{name, type, 0.0};
    const XMLElement* limit = e->FirstChildElement("limit");
    const char* effort = limit ? limit->Attribute("effort") : nullptr;
    char* end = nullptr;
    const double value = effort ? std::strtod(effort, &end) : 0.0;
    if (effort == nullptr || end == effort || *end != '\0' || !std::isfinite(value) ||
        !(value > 0.0)) {
      const std::string got =
          effort ? std::string("got '") + effort + "'"
                 : (limit ? std::string("it has none") : std::string("the joint has no <limit>"));
      out.push_back(
          {true,
           at(d, limit ? limit : e) + ": joint '" + name +
               "': <limit effort>: expected the joint's torque limit (N·m, > 0; Poise's motor "
               "for it gets ctrlrange = -effort effort), " +
               got,
           "give joint '" + name + "' <limit effort=\"TAU_MAX\" .../> (N·m; N if prismatic)"});
    } else {
      joint.effort = value;
    }
    urdf.joints.push_back(joint);
  }
  for (const std::string& link : urdf.links) {
    if (!children.count(link))
      urdf.roots.push_back(link);
  }
  if (urdf.roots.size() != 1) {
    std::string list;
    for (const std::string& r : urdf.roots)
      list += (list.empty() ? "" : ", ") + r;
    out.push_back({true,
                   "robot model '" + path +
                       "': expected one root link (the pelvis, which Poise "
                       "makes float), got " +
                       std::to_string(urdf.roots.size()) + (list.empty() ? "" : ": " + list),
                   "join the URDF's links into one tree with the pelvis at its root"});
    return false;
  }
  return true;
}

// What the description must give for a URDF: sites as link + offset and the keyframe's angles.
void check_description(const Description& d, const ParsedUrdf& urdf, std::vector<CheckItem>& out) {
  const std::set<std::string> links(urdf.links.begin(), urdf.links.end());
  std::string link_list;
  for (const std::string& l : urdf.links)
    link_list += (link_list.empty() ? "" : ", ") + l;
  for (const Site s : kAllSites) {
    const std::string role = site_role_name(s);
    const auto it = d.site_bodies.find(role);
    if (it == d.site_bodies.end()) {
      out.push_back(
          {true,
           d.where("sites." + role) +
               ": a URDF has no sites: expected {body: LINK, offset: [x, y, z]} (a "
               "link of " +
               d.model.filename().string() + " and the point in its frame, m)",
           "give sites: {" + role + ": {body: LINK, offset: [x, y, z]}} in " +
               (d.file.empty() ? std::string("a robot.yaml beside the URDF") : d.file.string())});
      continue;
    }
    if (!links.count(it->second.body)) {
      out.push_back({true,
                     d.where("sites." + role + ".body") + ": the URDF has no link '" +
                         it->second.body + "' (expected one of its links: " + link_list + ")",
                     "name one of the URDF's links in sites." + role + ".body"});
    }
  }
  if (d.keyframe_joints.empty()) {
    out.push_back({true,
                   d.where("keyframe_joints") +
                       ": missing: a URDF has no keyframes; expected the standing keyframe's joint "
                       "angles by joint name, degrees (keyframe_joints: {knee: 40, ...})",
                   "give keyframe_joints (and keyframe: its name) in the description; joints "
                   "left out stand at 0"});
  }
  std::set<std::string> joints;
  for (const UrdfJoint& j : urdf.joints)
    joints.insert(j.name);
  for (const auto& [name, degrees] : d.keyframe_joints) {
    (void)degrees;
    if (!joints.count(name)) {
      out.push_back({true,
                     d.where("keyframe_joints." + name) + ": the URDF has no joint '" + name +
                         "' (expected a revolute, continuous or prismatic joint of " +
                         d.model.filename().string() + ")",
                     "name one of the URDF's moving joints, or leave it out"});
    }
  }
}

std::string printed(XMLDocument& doc) {
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return std::string(printer.CStr(), static_cast<std::size_t>(printer.CStrSize() - 1));
}

// The URDF and the description checked against it: every problem found goes to `out`.
void read_urdf(const Description& d, XMLDocument& doc, ParsedUrdf& urdf,
               std::vector<CheckItem>& out) {
  if (parse_urdf(d, doc, urdf, out))
    check_description(d, urdf, out);
}

// The URDF text with <mujoco><compiler fusestatic="false"/></mujoco>: the root link has no
// joint in the URDF, and MuJoCo would fuse it into the world otherwise (fixed links stay
// bodies too, so a site may name them).
std::string staged_urdf(XMLDocument& doc) {
  XMLElement* robot = doc.RootElement();
  XMLElement* mujoco = robot->FirstChildElement("mujoco");
  if (mujoco == nullptr)
    mujoco = robot->InsertFirstChild(doc.NewElement("mujoco"))->ToElement();
  XMLElement* compiler = mujoco->FirstChildElement("compiler");
  if (compiler == nullptr)
    compiler = mujoco->InsertFirstChild(doc.NewElement("compiler"))->ToElement();
  compiler->SetAttribute("fusestatic", "false");
  return printed(doc);
}

// mj_saveLastXML of the model just loaded, as text (through a temporary file, removed).
std::string saved_mjcf(const mjModel* m, const std::string& model_path) {
  std::string tmpl = (std::filesystem::temp_directory_path() / "poise-urdf-XXXXXX").string();
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  if (fd < 0) {
    throw std::runtime_error(
        "robot model '" + model_path +
        "': cannot create a temporary file for its MJCF: " + std::strerror(errno));
  }
  close(fd);
  const std::string file(name.data());
  char error[1000] = "";
  const int saved = mj_saveLastXML(file.c_str(), m, error, sizeof(error));
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  std::error_code ec;
  std::filesystem::remove(file, ec);
  if (!saved || text.str().empty()) {
    throw std::runtime_error("robot model '" + model_path +
                             "': MuJoCo could not write its import as MJCF: " + error);
  }
  return text.str();
}

XMLElement* child_or_new(XMLDocument& doc, XMLElement* parent, const char* name, bool first) {
  XMLElement* e = parent->FirstChildElement(name);
  if (e != nullptr)
    return e;
  e = doc.NewElement(name);
  if (first)
    parent->InsertFirstChild(e);
  else
    parent->InsertEndChild(e);
  return e;
}

int id_of(const mjModel* m, mjtObj type, const XMLElement* e) {
  const char* name = e->Attribute("name");
  return name ? mj_name2id(m, type, name) : -1;
}

// The completion of one body of the saved MJCF and its subtree: the numbers at full precision
// from the compiled import (mj_saveLastXML writes 6 significant digits), the robot's contact
// classes, the actuated joints in dof order, the description's sites.
void complete_body(XMLDocument& doc, XMLElement* body, const mjModel* raw, const Description& d,
                   const ParsedUrdf& urdf, std::vector<std::string>& dof_joints) {
  const int b = id_of(raw, mjOBJ_BODY, body);
  if (b >= 0) {
    body->SetAttribute("pos", numbers(raw->body_pos + 3 * b, 3).c_str());
    body->SetAttribute("quat", numbers(raw->body_quat + 4 * b, 4).c_str());
  }
  // A massless body (a fixed frame link) keeps no <inertial>: MuJoCo rejects a zero mass there.
  if (b >= 0 && (raw->body_mass[b] > 0.0 || body->FirstChildElement("inertial") != nullptr)) {
    XMLElement* inertial = child_or_new(doc, body, "inertial", true);
    inertial->SetAttribute("pos", numbers(raw->body_ipos + 3 * b, 3).c_str());
    inertial->SetAttribute("quat", numbers(raw->body_iquat + 4 * b, 4).c_str());
    inertial->SetAttribute("mass", numbers(raw->body_mass + b, 1).c_str());
    inertial->SetAttribute("diaginertia", numbers(raw->body_inertia + 3 * b, 3).c_str());
  }
  int geom = 0;
  std::vector<XMLElement*> bodies;
  for (XMLElement* e = body->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "joint") {
      const int j = id_of(raw, mjOBJ_JOINT, e);
      if (j >= 0) {
        e->SetAttribute("pos", numbers(raw->jnt_pos + 3 * j, 3).c_str());
        e->SetAttribute("axis", numbers(raw->jnt_axis + 3 * j, 3).c_str());
        bool continuous = false;
        for (const UrdfJoint& u : urdf.joints)
          continuous = continuous || (u.type == "continuous" && u.name == e->Attribute("name"));
        if (continuous) {  // URDF ignores a continuous joint's lower and upper; MuJoCo 2.2.2 not
          e->DeleteAttribute("range");
          e->SetAttribute("limited", "false");
        } else if (raw->jnt_limited[j]) {
          e->SetAttribute("range", numbers(raw->jnt_range + 2 * j, 2).c_str());
        }
        if (raw->jnt_type[j] == mjJNT_HINGE || raw->jnt_type[j] == mjJNT_SLIDE)
          dof_joints.emplace_back(e->Attribute("name"));
      }
    } else if (tag == "geom") {
      const int g = b >= 0 && geom < raw->body_geomnum[b] ? raw->body_geomadr[b] + geom : -1;
      const auto names = urdf.geom_names.find(text_of(body->Attribute("name")));
      if (e->Attribute("name") == nullptr && names != urdf.geom_names.end() &&
          geom < static_cast<int>(names->second.size()) && !names->second[geom].empty())
        e->SetAttribute("name", names->second[geom].c_str());
      ++geom;
      if (g >= 0 && raw->geom_type[g] != mjGEOM_MESH) {
        const int n =
            raw->geom_type[g] == mjGEOM_SPHERE
                ? 1
                : (raw->geom_type[g] == mjGEOM_CAPSULE || raw->geom_type[g] == mjGEOM_CYLINDER ? 2
                                                                                               : 3);
        e->SetAttribute("pos", numbers(raw->geom_pos + 3 * g, 3).c_str());
        e->SetAttribute("quat", numbers(raw->geom_quat + 4 * g, 4).c_str());
        e->SetAttribute("size", numbers(raw->geom_size + 3 * g, n).c_str());
      }
      // The robot collides with the floor only (as the shipped MJCF robots: contype 2 /
      // conaffinity 1 against the floor's 1 / 2); visual geoms (0 / 0) stay as they are.
      if (!(e->IntAttribute("contype", 1) == 0 && e->IntAttribute("conaffinity", 1) == 0)) {
        e->SetAttribute("contype", 2);
        e->SetAttribute("conaffinity", 1);
      }
    } else if (tag == "body") {
      bodies.push_back(e);
    }
  }
  for (const auto& [role, point] : d.site_bodies) {
    if (point.body != text_of(body->Attribute("name")))
      continue;
    XMLElement* site = doc.NewElement("site");
    site->SetAttribute("name", body_site_name(role).c_str());
    site->SetAttribute("pos", numbers(point.offset.data(), 3).c_str());
    site->SetAttribute("size", "0.01");
    body->InsertEndChild(site);
  }
  for (XMLElement* child : bodies)
    complete_body(doc, child, raw, d, urdf, dof_joints);
}

// The keyframe's qpos: the description's angles (degrees) and the root raised until the two
// sole sites stand, on average, on z = 0.
void fill_keyframe(mjModel* m, const Description& d) {
  if (m->nkey < 1)
    return;
  for (int i = 0; i < m->nq; ++i)
    m->key_qpos[i] = m->qpos0[i];
  for (const auto& [name, degrees] : d.keyframe_joints) {
    const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (j < 0)
      continue;
    m->key_qpos[m->jnt_qposadr[j]] =
        m->jnt_type[j] == mjJNT_SLIDE ? degrees : degrees * M_PI / 180.0;
  }
  const int root = m->jnt_qposadr[0];
  m->key_qpos[root + 0] = 0.0;
  m->key_qpos[root + 1] = 0.0;
  m->key_qpos[root + 2] = 0.0;
  const int left = mj_name2id(m, mjOBJ_SITE, d.sites.left_sole.c_str());
  const int right = mj_name2id(m, mjOBJ_SITE, d.sites.right_sole.c_str());
  if (left < 0 || right < 0)
    return;  // Model::load names the missing site
  mjData* data = mj_makeData(m);
  if (data == nullptr)
    return;
  for (int i = 0; i < m->nq; ++i)
    data->qpos[i] = m->key_qpos[i];
  mj_kinematics(m, data);
  m->key_qpos[root + 2] = -0.5 * (data->site_xpos[3 * left + 2] + data->site_xpos[3 * right + 2]);
  mj_deleteData(data);
  // The root body stands there in qpos0 too (as an MJCF robot's body is written at its standing
  // height): a reset without the keyframe starts above the floor, not in it.
  const int body = m->jnt_bodyid[0];
  m->body_pos[3 * body + 2] = m->key_qpos[root + 2];
  m->qpos0[root + 2] = m->key_qpos[root + 2];
  m->qpos_spring[root + 2] = m->key_qpos[root + 2];
}

}  // namespace

std::vector<CheckItem> urdf_problems(const Description& d) {
  std::vector<CheckItem> out;
  XMLDocument doc;
  ParsedUrdf urdf;
  read_urdf(d, doc, urdf, out);
  return out;
}

mjModel* load_urdf(const Description& d, char* error, int error_size) {
  const std::string path = d.model.string();
  std::vector<CheckItem> problems;
  XMLDocument doc;
  ParsedUrdf urdf;
  read_urdf(d, doc, urdf, problems);
  if (!problems.empty()) {
    std::string message = problems.front().what;
    if (problems.size() > 1) {
      message += " (and " + std::to_string(problems.size() - 1) +
                 " more: `poise info --check` lists each)";
    }
    throw std::invalid_argument(message);
  }
  std::map<std::string, double> effort;
  for (const UrdfJoint& j : urdf.joints)
    effort[j.name] = j.effort;

  // 1. MuJoCo's import, written back as MJCF.
  std::unique_ptr<mjModel, void (*)(mjModel*)> raw(
      load_text(d.model, staged_urdf(doc), error, error_size), mj_deleteModel);
  if (!raw)
    return nullptr;
  const std::string saved = saved_mjcf(raw.get(), path);
  XMLDocument mjcf;
  if (mjcf.Parse(saved.c_str(), saved.size()) != tinyxml2::XML_SUCCESS) {
    throw std::runtime_error("robot model '" + path +
                             "': cannot read MuJoCo's MJCF of the import: " + mjcf.ErrorStr());
  }
  XMLElement* mujoco = mjcf.RootElement();
  XMLElement* world = mujoco ? mujoco->FirstChildElement("worldbody") : nullptr;
  XMLElement* root = world ? world->FirstChildElement("body") : nullptr;
  if (root == nullptr || root->NextSiblingElement("body") != nullptr) {
    throw std::runtime_error("robot model '" + path +
                             "': MuJoCo's import has no single root body (expected the link '" +
                             urdf.roots.front() + "')");
  }

  // 2. The robot: full-precision numbers, contact classes, sites; a free root joint.
  std::vector<std::string> dof_joints;
  complete_body(mjcf, root, raw.get(), d, urdf, dof_joints);
  XMLElement* free = mjcf.NewElement("freejoint");
  free->SetAttribute("name", "root");
  XMLElement* inertial = root->FirstChildElement("inertial");
  if (inertial != nullptr)
    root->InsertAfterChild(inertial, free);
  else
    root->InsertFirstChild(free);

  // 3. One torque motor per moving joint, in dof order, its range the URDF's effort.
  XMLElement* actuator = child_or_new(mjcf, mujoco, "actuator", false);
  for (const std::string& name : dof_joints) {
    const double tau = effort.count(name) ? effort[name] : 0.0;
    XMLElement* motor = mjcf.NewElement("motor");
    motor->SetAttribute("name", name.c_str());
    motor->SetAttribute("joint", name.c_str());
    motor->SetAttribute("gear", "1");
    motor->SetAttribute("ctrllimited", "true");
    const double range[2] = {-tau, tau};
    motor->SetAttribute("ctrlrange", numbers(range, 2).c_str());
    actuator->InsertEndChild(motor);
  }

  // 4. The standing keyframe (its qpos is set once the model is compiled).
  XMLElement* keyframe = child_or_new(mjcf, mujoco, "keyframe", false);
  XMLElement* key = mjcf.NewElement("key");
  key->SetAttribute("name", d.keyframe.empty() ? "standing" : d.keyframe.c_str());
  keyframe->InsertEndChild(key);

  // 5. The world the shipped MJCF robots have: 1 ms steps, a floor, lights, the offscreen size.
  XMLElement* option = child_or_new(mjcf, mujoco, "option", true);
  if (option->Attribute("timestep") == nullptr)
    option->SetAttribute("timestep", "0.001");
  XMLElement* visual = child_or_new(mjcf, mujoco, "visual", true);
  child_or_new(mjcf, visual, "global", false)->SetAttribute("offwidth", 1280);
  visual->FirstChildElement("global")->SetAttribute("offheight", 720);
  child_or_new(mjcf, visual, "quality", false)->SetAttribute("shadowsize", 2048);
  XMLElement* asset = mujoco->FirstChildElement("asset");
  if (asset == nullptr)
    asset = mujoco->InsertAfterChild(visual, mjcf.NewElement("asset"))->ToElement();
  XMLElement* texture = mjcf.NewElement("texture");
  texture->SetAttribute("name", "poise_grid");
  texture->SetAttribute("type", "2d");
  texture->SetAttribute("builtin", "checker");
  texture->SetAttribute("rgb1", "0.3 0.35 0.4");
  texture->SetAttribute("rgb2", "0.2 0.25 0.3");
  texture->SetAttribute("width", 512);
  texture->SetAttribute("height", 512);
  asset->InsertEndChild(texture);
  XMLElement* material = mjcf.NewElement("material");
  material->SetAttribute("name", "poise_grid");
  material->SetAttribute("texture", "poise_grid");
  material->SetAttribute("texrepeat", "8 8");
  material->SetAttribute("reflectance", "0.1");
  asset->InsertEndChild(material);
  XMLElement* floor = mjcf.NewElement("geom");
  floor->SetAttribute("name", "floor");
  floor->SetAttribute("type", "plane");
  floor->SetAttribute("size", "20 20 0.1");
  floor->SetAttribute("material", "poise_grid");
  floor->SetAttribute("contype", 1);
  floor->SetAttribute("conaffinity", 2);
  floor->SetAttribute("condim", 3);
  floor->SetAttribute("friction", "1 0.005 0.0001");
  floor->SetAttribute("rgba", "0.75 0.75 0.8 1");  // the shipped MJCF floors' (their default)
  world->InsertFirstChild(floor);
  const char* lights[2][5] = {{"poise_sun", "0 0 4", "0 0 -1", "true", "0.8 0.8 0.8"},
                              {"poise_fill", "2 -2 3", "-1 1 -1", "false", "0.3 0.3 0.3"}};
  for (int i = 1; i >= 0; --i) {
    XMLElement* light = mjcf.NewElement("light");
    light->SetAttribute("name", lights[i][0]);
    light->SetAttribute("pos", lights[i][1]);
    light->SetAttribute("dir", lights[i][2]);
    light->SetAttribute("directional", lights[i][3]);
    light->SetAttribute("diffuse", lights[i][4]);
    world->InsertFirstChild(light);
  }

  const std::string text = printed(mjcf);
  // Under a name of its own in the URDF's folder (its mesh files resolve as the URDF's).
  const std::filesystem::path staged =
      d.model.parent_path() / (d.model.stem().string() + ".poise.xml");
  mjModel* m = load_text(staged, text, error, error_size);
  if (m == nullptr)
    return nullptr;
  fill_keyframe(m, d);
  return m;
}

}  // namespace poise::robot::detail
