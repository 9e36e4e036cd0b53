// eodm.Robot: a spherized URDF, posed by forward kinematics and checked against a map, one
// configuration or a batch of them (docs/python.md, docs/robot.md).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "eodm/robot/motion_check.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/sphere_check.hpp"

namespace eodm::python {

namespace {

using eodm::robot::RobotModel;
using eodm::robot::RobotPlacement;
using eodm::robot::RobotPose;
using eodm::robot::SphereCheck;
using eodm::robot::SphereRule;
using eodm::robot::SphereStatus;

using Joints = py::array_t<double, py::array::c_style | py::array::forcecast>;

uint8_t sphereCode(SphereStatus s) {
  switch (s) {
    case SphereStatus::Free: return kFree;
    case SphereStatus::Near: return kNear;
    case SphereStatus::Collision: return kCollision;
    case SphereStatus::Outside: return kOutside;
  }
  return kOutside;
}

SphereRule ruleOf(const std::string& s) {
  if (s == "exact") return SphereRule::Exact;
  if (s == "conservative") return SphereRule::Conservative;
  throw py::value_error("rule must be 'exact' or 'conservative', not '" + s + "'");
}

// base: None, a translation (3,), or a 4 x 4 homogeneous transform, in map units.
RobotPlacement placementOf(const py::object& base, double unitsPerMetre) {
  RobotPlacement p;
  p.unitsPerMetre = unitsPerMetre;
  if (base.is_none()) return p;
  const Joints b = Joints::ensure(base);
  if (b && b.ndim() == 1 && b.shape(0) == 3) {
    p.base.translation() = Eigen::Vector3d(b.data()[0], b.data()[1], b.data()[2]);
  } else if (b && b.ndim() == 2 && b.shape(0) == 4 && b.shape(1) == 4) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = b.data()[4 * r + c];
    p.base.matrix() = m;
  } else {
    throw py::value_error("base must be None, a translation of shape (3,) or a 4 x 4 transform");
  }
  return p;
}

// One configuration's spheres in the map's frame.
struct PyPose {
  RobotPose pose;
  py::array_t<double> centres() const {
    py::array_t<double> c({static_cast<py::ssize_t>(pose.size()), py::ssize_t{3}});
    for (size_t i = 0; i < pose.size(); ++i)
      for (int a = 0; a < 3; ++a) c.mutable_data()[3 * i + a] = pose.centres[i][a];
    return c;
  }
  py::array_t<double> radii() const { return py::array_t<double>(pose.radii.size(), pose.radii.data()); }
};

// The per-sphere answer for one pose: RobotCheck(status, distance, first_hit, collides).
py::object checkPose(const RobotPose& pose, const py::object& map, const std::string& rule) {
  const eodm::Map& m = mapOf(map);
  std::vector<SphereCheck> out(pose.size());
  {
    py::gil_scoped_release free;
    eodm::robot::checkSpheres(m, pose, out.data(), ruleOf(rule));
  }
  py::array_t<uint8_t> status(out.size());
  py::array_t<double> distance(out.size());
  py::object first = py::none();
  for (size_t i = 0; i < out.size(); ++i) {
    status.mutable_data()[i] = sphereCode(out[i].status);
    distance.mutable_data()[i] = out[i].distance;
    if (first.is_none() && out[i].status != SphereStatus::Free) first = py::int_(i);
  }
  return py::module_::import("eodm").attr("RobotCheck")(status, distance, first, py::bool_(!first.is_none()));
}

class PyRobot {
 public:
  static PyRobot fromUrdf(const std::string& path) {
    checkedPath(path, "path");
    PyRobot r;
    r.model_ = std::make_shared<RobotModel>(RobotModel::load(path));
    return r;
  }

  const RobotModel& model() const { return *model_; }

  // Poses the robot (and keeps the pose for check()).
  PyPose pose(const Joints& joints, const py::object& base, double unitsPerMetre) {
    if (joints.ndim() != 1 || static_cast<size_t>(joints.shape(0)) != model_->dof())
      throw py::value_error("joints must have shape (" + std::to_string(model_->dof()) + ",) for " + model_->name() +
                            "; got " + std::to_string(joints.ndim()) + " dimensions of " +
                            std::to_string(joints.ndim() ? joints.shape(0) : 0));
    model_->pose(joints.data(), placementOf(base, unitsPerMetre), last_.pose);
    posed_ = true;
    return last_;
  }

  py::object check(const py::object& map, const std::string& rule) const {
    if (!posed_) throw py::value_error("pose() the robot before check(map)");
    const RobotPose pose = last_.pose;  // a copy: pose() from another thread may run while the GIL is released
    return checkPose(pose, map, rule);
  }

  // A batch of configurations (m, dof): whether each collides (any sphere not free), the GIL
  // released for the whole batch.
  py::array_t<bool> collides(const py::object& map, const Joints& configurations, const py::object& base,
                             double unitsPerMetre, const std::string& rule) const {
    const size_t dof = model_->dof();
    if (configurations.ndim() != 2 || static_cast<size_t>(configurations.shape(1)) != dof)
      throw py::value_error("configurations must have shape (m, " + std::to_string(dof) + ")");
    const eodm::Map& m = mapOf(map);
    const RobotPlacement placement = placementOf(base, unitsPerMetre);
    const SphereRule r = ruleOf(rule);
    const size_t n = static_cast<size_t>(configurations.shape(0));
    py::array_t<bool> out(n);
    bool* o = out.mutable_data();
    // The call's own copy, read with the GIL released (numpy_batch.hpp says why).
    const std::vector<double> copy(configurations.data(), configurations.data() + n * dof);
    const double* q = copy.data();
    {
      py::gil_scoped_release free;
      RobotPose pose;
      for (size_t i = 0; i < n; ++i) {
        model_->pose(q + dof * i, placement, pose);
        o[i] = eodm::robot::collides(m, pose, r);
      }
    }
    return out;
  }

  // The certified check of the straight joint-space motion q0 -> q1 (docs/robot.md, "Motions"):
  // Motion(status, t), the GIL released.
  py::object checkMotion(const py::object& map, const Joints& q0, const Joints& q1, const py::object& base,
                         double unitsPerMetre, const py::object& tolerance) const {
    const size_t dof = model_->dof();
    for (const Joints* q : {&q0, &q1})
      if (q->ndim() != 1 || static_cast<size_t>(q->shape(0)) != dof)
        throw py::value_error("q0 and q1 must have shape (" + std::to_string(dof) + ",) for " + model_->name());
    const eodm::Map& m = mapOf(map);
    const RobotPlacement placement = placementOf(base, unitsPerMetre);
    const double tol = tolerance.is_none() ? -1.0 : tolerance.cast<double>();
    if (!tolerance.is_none() && !(tol > 0)) throw py::value_error("tolerance must be positive");
    eodm::robot::MotionCheck result;
    const std::vector<double> from(q0.data(), q0.data() + dof), to(q1.data(), q1.data() + dof);  // as in collides()
    try {
      py::gil_scoped_release free;
      eodm::robot::MotionScratch scratch;
      result = eodm::robot::checkMotion(m, *model_, placement, from.data(), to.data(), scratch, tol);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
    return py::module_::import("eodm").attr("Motion")(py::int_(statusCode(result.status)), py::float_(result.t));
  }

 private:
  std::shared_ptr<RobotModel> model_;
  PyPose last_;
  bool posed_ = false;
};

}  // namespace

void bindRobot(py::module_& m) {
  py::class_<PyPose>(m, "Pose", "A configuration's collision spheres in the map's frame and units.")
      .def_property_readonly("centres", &PyPose::centres, "(n, 3) sphere centres")
      .def_property_readonly("radii", &PyPose::radii, "(n,) Euclidean radii")
      .def("check", [](const PyPose& p, const py::object& map, const std::string& rule) { return checkPose(p.pose, map, rule); },
           py::arg("map"), py::kw_only(), py::arg("rule") = "exact",
           "RobotCheck(status, distance, first_hit, collides) for every sphere");
  py::class_<PyRobot>(m, "Robot", "A robot of collision spheres from a spherized URDF (docs/robot.md).")
      .def_static("from_urdf", &PyRobot::fromUrdf, py::arg("path"))
      .def_property_readonly("name", [](const PyRobot& r) { return r.model().name(); })
      .def_property_readonly("dof", [](const PyRobot& r) { return r.model().dof(); })
      .def_property_readonly("joint_names", [](const PyRobot& r) { return r.model().jointNames(); })
      .def_property_readonly("lower_limits", [](const PyRobot& r) { return r.model().lowerLimits(); })
      .def_property_readonly("upper_limits", [](const PyRobot& r) { return r.model().upperLimits(); })
      .def_property_readonly("sphere_count", [](const PyRobot& r) { return r.model().sphereCount(); })
      .def("pose", &PyRobot::pose, py::arg("joints"), py::kw_only(), py::arg("base") = py::none(),
           py::arg("units_per_metre") = 1.0,
           "Forward kinematics: the spheres at these joint values, the base a translation (3,) or a 4 x 4 "
           "transform in map units; check(map) then checks this pose.")
      .def("check", &PyRobot::check, py::arg("map"), py::kw_only(), py::arg("rule") = "exact",
           "RobotCheck(status, distance, first_hit, collides) of the last pose")
      .def("collides", &PyRobot::collides, py::arg("map"), py::arg("configurations"), py::kw_only(),
           py::arg("base") = py::none(), py::arg("units_per_metre") = 1.0, py::arg("rule") = "exact",
           "For a batch (m, dof) of configurations: whether each one's spheres touch an obstacle or leave the map.")
      .def("check_motion", &PyRobot::checkMotion, py::arg("map"), py::arg("q0"), py::arg("q1"), py::kw_only(),
           py::arg("base") = py::none(), py::arg("units_per_metre") = 1.0, py::arg("tolerance") = py::none(),
           "Motion(status, t): the certified check of the straight joint-space motion q0 -> q1, which misses no "
           "contact anywhere along it (a sphere within the tolerance, default 0.1 mm, counts as touching).");
}

}  // namespace eodm::python
