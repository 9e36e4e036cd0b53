// A RobotModel as bytes and back (RobotModel::toBytes, fromBytes): the kinematic chain and the
// spheres, without the URDF, for a process that has no urdfdom (the viewer's WebAssembly build,
// web/build.sh). Little-endian, "EODMROB1" first; every count and index is checked on reading,
// so bytes from anywhere give a model or a LoadError, never a bad index.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "eodm/robot/robot_model.hpp"

namespace eodm::robot {

namespace {

constexpr char kMagic[8] = {'E', 'O', 'D', 'M', 'R', 'O', 'B', '1'};

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void text(const std::string& s) {
    put(static_cast<uint32_t>(s.size()));
    out += s;
  }
  void vector(const Eigen::Vector3d& v) {
    for (int a = 0; a < 3; ++a) put(v[a]);
  }
  std::string out;
};

class Reader {
 public:
  explicit Reader(const std::string& b) : bytes_(b) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string text() {
    const uint32_t n = get<uint32_t>();
    need(n);
    std::string s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  double number() {
    const double v = get<double>();
    if (!std::isfinite(v)) fail("a number that is not finite");
    return v;
  }
  Eigen::Vector3d vector() {
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a) v[a] = number();
    return v;
  }
  bool atEnd() const { return at_ == bytes_.size(); }
  // A count of records of at least `each` bytes: no more than the bytes left can hold.
  uint32_t count(size_t each) {
    const uint32_t n = get<uint32_t>();
    if (n > (bytes_.size() - at_) / each) fail("a count larger than the bytes hold");
    return n;
  }
  [[noreturn]] static void fail(const std::string& what) { throw LoadError("robot model bytes: " + what); }

 private:
  void need(size_t n) const {
    if (n > bytes_.size() - at_) fail("truncated");
  }
  const std::string& bytes_;
  size_t at_ = 0;
};

}  // namespace

std::string RobotModel::toBytes() const {
  Writer w;
  w.out.append(kMagic, sizeof kMagic);
  w.text(name_);
  w.put(static_cast<uint32_t>(joints_.size()));
  for (const Joint& j : joints_) {
    w.text(j.name);
    w.put(static_cast<uint8_t>(j.type));
    w.put(j.lower);
    w.put(j.upper);
  }
  w.put(static_cast<uint32_t>(bodies_.size()));
  for (const Body& b : bodies_) {
    w.vector(b.fixed.translation());
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) w.put(b.fixed.linear()(r, c));
    w.vector(b.axis);
    w.put(static_cast<int32_t>(b.axisIndex));
    w.put(b.axisSign);
    w.put(static_cast<int32_t>(b.parent));
    w.put(static_cast<int32_t>(b.dof));
    w.put(static_cast<uint8_t>(b.type));
    w.put(b.multiplier);
    w.put(b.offset);
  }
  w.put(static_cast<uint32_t>(spheres_.size()));
  for (size_t i = 0; i < spheres_.size(); ++i) {
    w.text(spheres_[i].link);
    w.put(static_cast<int32_t>(spheres_[i].indexInLink));
    w.vector(spheres_[i].centre);
    w.put(spheres_[i].radius);
    w.vector(bodySpheres_[i].centre);
    w.put(bodySpheres_[i].radius);
    w.put(static_cast<int32_t>(bodySpheres_[i].body));
  }
  return w.out;
}

RobotModel RobotModel::fromBytes(const std::string& bytes) {
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    Reader::fail("not a robot model (bad magic)");
  Reader r(bytes);
  for (size_t i = 0; i < sizeof kMagic; ++i) r.get<char>();
  RobotModel m;
  m.name_ = r.text();
  auto typeOf = [](uint8_t t) {
    if (t > static_cast<uint8_t>(JointType::Prismatic)) Reader::fail("an unknown joint type");
    return static_cast<JointType>(t);
  };
  for (uint32_t n = r.count(4 + 1 + 16), i = 0; i < n; ++i) {
    Joint j;
    j.name = r.text();
    j.type = typeOf(r.get<uint8_t>());
    j.lower = r.number();
    j.upper = r.number();
    m.joints_.push_back(j);
  }
  for (uint32_t n = r.count(8 * 15 + 4 * 3 + 1 + 24), i = 0; i < n; ++i) {
    Body b;
    b.fixed.translation() = r.vector();
    for (int row = 0; row < 3; ++row)
      for (int c = 0; c < 3; ++c) b.fixed.linear()(row, c) = r.number();
    b.axis = r.vector();
    if (std::abs(b.axis.norm() - 1) > 1e-9) Reader::fail("a joint axis that is not a unit vector");
    b.axisIndex = r.get<int32_t>();
    b.axisSign = r.number();
    b.parent = r.get<int32_t>();
    b.dof = r.get<int32_t>();
    b.type = typeOf(r.get<uint8_t>());
    b.multiplier = r.number();
    b.offset = r.number();
    // The walk of pose(): parents first, a joint value for every body but the root.
    const bool root = i == 0;
    if (b.axisIndex < -1 || b.axisIndex > 2 || (root ? b.parent != -1 : (b.parent < 0 || b.parent >= static_cast<int>(i))) ||
        (!root && (b.dof < 0 || b.dof >= static_cast<int>(m.joints_.size()))))
      Reader::fail("body " + std::to_string(i) + " names a parent, joint or axis that does not exist");
    m.bodies_.push_back(b);
  }
  if (m.bodies_.empty()) Reader::fail("no bodies");
  for (uint32_t n = r.count(4 + 4 + 8 * 8 + 4), i = 0; i < n; ++i) {
    Sphere s;
    s.link = r.text();
    s.indexInLink = r.get<int32_t>();
    s.centre = r.vector();
    s.radius = r.number();
    BodySphere b;
    b.centre = r.vector();
    b.radius = r.number();
    if (s.radius < 0 || b.radius < 0) Reader::fail("a sphere of negative radius");
    b.body = r.get<int32_t>();
    if (b.body < 0 || b.body >= static_cast<int>(m.bodies_.size())) Reader::fail("a sphere on a body that does not exist");
    m.spheres_.push_back(s);
    m.bodySpheres_.push_back(b);
  }
  if (m.spheres_.empty()) Reader::fail("no spheres");
  if (!r.atEnd()) Reader::fail("bytes after the model");
  m.deriveAxisOffsets();
  return m;
}

}  // namespace eodm::robot
