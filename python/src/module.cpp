// The eodm Python module's native part, eodm._eodm (python/eodm/__init__.py re-exports it):
// one Error type for every failure the runtime and the compiler report.
#include <stdexcept>

#include "bindings.hpp"

PYBIND11_MODULE(_eodm, m) {
  namespace py = pybind11;
  using namespace eodm::python;
  m.doc() = "EODM: exact distance and collision queries on compiled .eodm maps (docs/python.md)";
  static py::exception<eodm::Error> error(m, "Error", PyExc_RuntimeError);
  // The compiler's and the robot loader's errors carry eodmc's messages: the same Error
  // (eodm::Error itself is translated by the registration above).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::builtin_exception&) {
      throw;  // ValueError, TypeError, ...: pybind11's own translation
    } catch (const std::invalid_argument&) {
      throw;  // ValueError
    } catch (const std::runtime_error& e) {
      error(e.what());  // eodmc::InputError, eodm::robot::LoadError, a file that cannot be written
    }
  });
  m.attr("FREE") = kFree;
  m.attr("COLLISION") = kCollision;
  m.attr("OUTSIDE") = kOutside;
  m.attr("NEAR") = kNear;
  bindMap(m);
  bindAtlas(m);
  bindCompiler(m);
  bindRobot(m);
}
