// RobotModel::load: a URDF, read by urdfdom, turned into the flat body tree of robot_model.hpp.
#include <tinyxml.h>

#include <cerrno>
#include <cmath>
#include <console_bridge/console.h>
#include <cstring>
#include <map>
#include <unistd.h>
#include <urdf_parser/urdf_parser.h>

#include "eodm/regular_file.hpp"

#include "eodm/robot/robot_model.hpp"

namespace eodm::robot {

namespace {

constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void fail(const std::string& path, const std::string& why) { throw LoadError(path + ": " + why); }

// Through the one rule for files read (eodm/regular_file.hpp): a FIFO or device as the URDF is
// refused before it is opened, where a blocking open would wait for a writer.
std::string readFile(const std::string& path) {
  const eodm::RegularFile file = eodm::openRegularFile(path);
  if (file.fd < 0) throw LoadError(file.error);
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t got = ::read(file.fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      const int e = errno;
      ::close(file.fd);
      fail(path, std::string("read error: ") + std::strerror(e));
    }
    if (got == 0) break;
    text.append(buffer, static_cast<size_t>(got));
  }
  ::close(file.fd);
  return text;
}

// urdfdom reports why it rejects a file through console_bridge, on stderr by default. While one
// parse runs, errors are kept for the LoadError instead; anything milder goes where it went.
// (console_bridge's handler is process-wide: loads are not meant to race other urdfdom users.)
class ParseMessages : public console_bridge::OutputHandler {
 public:
  ParseMessages() : previous_(console_bridge::getOutputHandler()) { console_bridge::useOutputHandler(this); }
  ~ParseMessages() override { console_bridge::restorePreviousOutputHandler(); }
  ParseMessages(const ParseMessages&) = delete;
  ParseMessages& operator=(const ParseMessages&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char* file, int line) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (errors_.empty()) errors_ = text;
    } else if (previous_ != nullptr) {
      previous_->log(text, level, file, line);
    }
  }

  const std::string& firstError() const { return errors_; }

 private:
  console_bridge::OutputHandler* previous_;
  std::string errors_;
};

urdf::ModelInterfaceSharedPtr parse(const std::string& path, const std::string& xml) {
  ParseMessages messages;
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    fail(path, std::string("not a valid URDF: ") + e.what());
  }
  if (!model) {
    const std::string& why = messages.firstError();
    fail(path, "not a valid URDF" + (why.empty() ? std::string() : ": " + why));
  }
  return model;
}

// The names of the <robot>'s <link> and <joint> elements in file order, which urdfdom (keeping
// them in maps by name) forgets. urdfdom parses with TinyXML too, so the text is known to parse.
struct FileOrder {
  std::vector<std::string> links, joints;
};

FileOrder fileOrder(const std::string& xml) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  FileOrder order;
  const TiXmlElement* robot = doc.RootElement();
  for (const TiXmlElement* e = robot ? robot->FirstChildElement() : nullptr; e; e = e->NextSiblingElement()) {
    const char* name = e->Attribute("name");
    if (name == nullptr) continue;
    if (std::strcmp(e->Value(), "link") == 0) order.links.push_back(name);
    if (std::strcmp(e->Value(), "joint") == 0) order.joints.push_back(name);
  }
  return order;
}

Eigen::Isometry3d isometry(const urdf::Pose& pose) {
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

bool isMovable(const urdf::Joint& j) {
  return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS || j.type == urdf::Joint::PRISMATIC;
}

const char* geometryName(int type) {
  switch (type) {
    case urdf::Geometry::BOX: return "box";
    case urdf::Geometry::CYLINDER: return "cylinder";
    case urdf::Geometry::MESH: return "mesh";
    default: return "non-sphere";
  }
}

}  // namespace

// RobotModel::load, stage by stage: the degrees of freedom, the bodies, the spheres.
class UrdfLoader {
 public:
  UrdfLoader(const std::string& path, const std::string& xml)
      : path_(path), urdf_(parse(path, xml)), order_(fileOrder(xml)) {}

  RobotModel load() {
    model_.name_ = urdf_->getName();
    addDofs();
    addBodies();
    addSpheres();
    model_.deriveAxisOffsets();
    return std::move(model_);
  }

 private:
  // Degrees of freedom: the movable joints that mimic nothing, in file order.
  void addDofs() {
    for (const std::string& name : order_.joints) {
      const urdf::JointConstSharedPtr j = urdf_->getJoint(name);
      if (!j) continue;
      if (j->type == urdf::Joint::FLOATING || j->type == urdf::Joint::PLANAR || j->type == urdf::Joint::UNKNOWN)
        fail(path_, "joint '" + name + "' is " +
                        (j->type == urdf::Joint::FLOATING ? "floating" : j->type == urdf::Joint::PLANAR ? "planar" : "of unknown type") +
                        "; eodm::robot models revolute, continuous, prismatic and fixed joints");
      if (!isMovable(*j) || j->mimic) continue;
      Joint joint;
      joint.name = name;
      joint.type = j->type == urdf::Joint::REVOLUTE ? JointType::Revolute
                   : j->type == urdf::Joint::CONTINUOUS ? JointType::Continuous
                                                         : JointType::Prismatic;
      if (joint.type == JointType::Continuous) {
        joint.lower = -kPi, joint.upper = kPi;
      } else {
        if (!j->limits) fail(path_, "joint '" + name + "' has no <limit>");
        joint.lower = j->limits->lower, joint.upper = j->limits->upper;
        if (!(joint.lower <= joint.upper)) fail(path_, "joint '" + name + "' has lower limit above upper limit");
      }
      dofOf_[name] = static_cast<int>(model_.joints_.size());
      model_.joints_.push_back(joint);
    }
  }

  // A movable joint's value as multiplier * q[dof] + offset, following mimic chains to a dof.
  void drive(const urdf::Joint& joint, RobotModel::Body& body) const {
    const urdf::Joint* j = &joint;
    for (size_t steps = 0; j->mimic; ++steps) {
      const urdf::JointConstSharedPtr leader = urdf_->getJoint(j->mimic->joint_name);
      if (!leader || !isMovable(*leader))
        fail(path_, "joint '" + j->name + "' mimics '" + j->mimic->joint_name + "', which is not a movable joint");
      if (steps > order_.joints.size()) fail(path_, "joint '" + joint.name + "' is in a cycle of mimic joints");
      body.offset += body.multiplier * j->mimic->offset;
      body.multiplier *= j->mimic->multiplier;
      j = leader.get();
    }
    body.dof = dofOf_.at(j->name);
  }

  // The body a movable joint moves, hung from the body `parent` at `jointInBody`.
  RobotModel::Body movingBody(const urdf::Joint& j, int parent, const Eigen::Isometry3d& jointInBody) const {
    RobotModel::Body body;
    body.fixed = jointInBody;
    body.parent = parent;
    body.type = j.type == urdf::Joint::PRISMATIC ? JointType::Prismatic : JointType::Revolute;
    const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (!(axis.norm() > 0) || !axis.allFinite()) fail(path_, "joint '" + j.name + "' has no axis direction");
    body.axis = axis.normalized();
    for (int k = 0; k < 3; ++k)
      if (std::fabs(body.axis[k]) == 1.0) body.axisIndex = k, body.axisSign = body.axis[k];
    drive(j, body);
    return body;
  }

  // Bodies, parents first, by a walk from the root link. Each link is given the body it moves
  // with and its frame in that body's frame (the product of the fixed joints between them).
  void addBodies() {
    model_.bodies_.push_back(RobotModel::Body{});
    std::vector<urdf::LinkConstSharedPtr> stack{urdf_->getRoot()};
    linkPlace_[stack.back()->name] = {0, Eigen::Isometry3d::Identity()};
    while (!stack.empty()) {
      const urdf::LinkConstSharedPtr link = stack.back();
      stack.pop_back();
      const Placed here = linkPlace_.at(link->name);
      for (const urdf::JointSharedPtr& j : link->child_joints) {
        const Eigen::Isometry3d jointInBody = here.inBody * isometry(j->parent_to_joint_origin_transform);
        if (!isMovable(*j)) {
          linkPlace_[j->child_link_name] = {here.body, jointInBody};
        } else {
          const RobotModel::Body body = movingBody(*j, here.body, jointInBody);
          linkPlace_[j->child_link_name] = {static_cast<int>(model_.bodies_.size()), Eigen::Isometry3d::Identity()};
          model_.bodies_.push_back(body);
        }
        stack.push_back(urdf_->getLink(j->child_link_name));
      }
    }
  }

  // Spheres, by link in file order, then by <collision> element.
  void addSpheres() {
    for (const std::string& name : order_.links) {
      const urdf::LinkConstSharedPtr link = urdf_->getLink(name);
      if (!link) continue;
      const auto place = linkPlace_.find(name);
      if (place == linkPlace_.end()) fail(path_, "link '" + name + "' is not connected to the root link");
      int index = 0;
      for (const urdf::CollisionSharedPtr& c : link->collision_array) addSphere(name, index++, c, place->second);
    }
    if (model_.spheres_.empty())
      fail(path_, "no sphere collision geometry; eodm::robot needs a URDF whose <collision> elements are spheres");
  }

  struct Placed {
    int body;
    Eigen::Isometry3d inBody;
  };

  void addSphere(const std::string& name, int index, const urdf::CollisionSharedPtr& c, const Placed& place) {
    if (!c || !c->geometry) fail(path_, "link '" + name + "' has a <collision> without geometry");
    if (c->geometry->type != urdf::Geometry::SPHERE)
      fail(path_, "link '" + name + "' has a " + geometryName(c->geometry->type) +
                      " collision geometry; eodm::robot checks spheres only (use a spherized URDF)");
    const double radius = static_cast<const urdf::Sphere&>(*c->geometry).radius;
    if (!(radius >= 0) || !std::isfinite(radius))
      fail(path_, "link '" + name + "' has a sphere of radius " + std::to_string(radius));
    Sphere s;
    s.link = name;
    s.indexInLink = index;
    s.centre = Eigen::Vector3d(c->origin.position.x, c->origin.position.y, c->origin.position.z);
    s.radius = radius;
    if (!s.centre.allFinite()) fail(path_, "link '" + name + "' has a sphere whose centre is not finite");
    RobotModel::BodySphere b;
    b.body = place.body;
    b.centre = place.inBody * s.centre;
    b.radius = radius;
    model_.spheres_.push_back(s);
    model_.bodySpheres_.push_back(b);
  }

  const std::string& path_;
  const urdf::ModelInterfaceSharedPtr urdf_;
  const FileOrder order_;
  RobotModel model_;
  std::map<std::string, int> dofOf_;
  std::map<std::string, Placed> linkPlace_;
};

RobotModel RobotModel::load(const std::string& path) { return UrdfLoader(path, readFile(path)).load(); }

}  // namespace eodm::robot
