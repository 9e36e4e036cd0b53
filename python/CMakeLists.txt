# The Python module (docs/python.md): eodm._eodm with pybind11, and the eodm package around it,
# laid out in the build tree as ${CMAKE_BINARY_DIR}/python/eodm so that PYTHONPATH=build/python
# imports it.
pybind11_add_module(eodm_python MODULE NO_EXTRAS
  src/module.cpp
  src/map_binding.cpp
  src/compiler_binding.cpp
  src/robot_binding.cpp)
set_target_properties(eodm_python PROPERTIES
  OUTPUT_NAME _eodm
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/eodm)
target_link_libraries(eodm_python PRIVATE eodm::runtime eodm::compiler_internals eodm::robot)
add_custom_command(TARGET eodm_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/eodm/__init__.py
          ${CMAKE_BINARY_DIR}/python/eodm/__init__.py)

# Where the system interpreter finds packages for this prefix: its own platlib when that lies
# under the prefix (Debian: /usr/local/lib/python3.X/dist-packages for /usr/local), else the
# prefix's standard site-packages.
if(NOT EODM_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python_EXECUTABLE} -c "import sysconfig; p = '${CMAKE_INSTALL_PREFIX}'.rstrip('/'); d = sysconfig.get_path('platlib'); print(d if d.startswith(p + '/') else sysconfig.get_path('platlib', 'posix_prefix', vars={'base': p, 'platbase': p}))"
    OUTPUT_VARIABLE EODM_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
set(EODM_PYTHON_INSTALL_DIR "${EODM_PYTHON_INSTALL_DIR}" CACHE PATH "Where cmake --install puts the eodm package")
install(TARGETS eodm_python LIBRARY DESTINATION ${EODM_PYTHON_INSTALL_DIR}/eodm COMPONENT python)
install(FILES eodm/__init__.py DESTINATION ${EODM_PYTHON_INSTALL_DIR}/eodm COMPONENT python)

# The pytest suite, with the build's package first on the path; skipped (with the reason) when the
# interpreter has no pytest or numpy.
if(EODM_BUILD_TESTS)
  set(EODM_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
      "The shared test data (maps/octomap/ ...); tests that need it skip when it is absent")
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE EODM_PYTEST_MISSING
                  OUTPUT_QUIET ERROR_QUIET)
  if(EODM_PYTEST_MISSING)
    add_test(NAME Python.Module COMMAND ${CMAKE_COMMAND} -E echo
             "skipped: ${Python_EXECUTABLE} has no pytest or numpy (Debian: python3-pytest python3-numpy)")
    set_tests_properties(Python.Module PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:")
  else()
    add_test(NAME Python.Module
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(Python.Module PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;EODM_SHARED_DIR=${EODM_SHARED_DIR}")
  endif()
endif()
