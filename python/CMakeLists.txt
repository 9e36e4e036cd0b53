# The Python module (docs/python.md): eodm._eodm with pybind11, and the eodm package around it,
# laid out in the build tree as ${CMAKE_BINARY_DIR}/python/eodm so that PYTHONPATH=build/python
# imports it.
pybind11_add_module(eodm_python MODULE NO_EXTRAS
  src/module.cpp
  src/map_binding.cpp
  src/atlas_binding.cpp
  src/compiler_binding.cpp
  src/robot_binding.cpp)
set_target_properties(eodm_python PROPERTIES
  OUTPUT_NAME _eodm
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/eodm)
target_link_libraries(eodm_python PRIVATE eodm::runtime eodm::compiler_internals eodm::robot)
# The package's Python files (eodm.atlas: the Dask build, docs/atlas.md) go beside the module, copied
# on every build (a target of its own: an edit of one reaches the build tree without a relink).
set(EODM_PYTHON_FILES eodm/__init__.py eodm/atlas.py eodm/_tile_task.py)
list(TRANSFORM EODM_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE EODM_PYTHON_SOURCES)
add_custom_target(eodm_python_files ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/python/eodm
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${EODM_PYTHON_SOURCES} ${CMAKE_BINARY_DIR}/python/eodm/
  COMMENT "The eodm package's Python files")
add_dependencies(eodm_python eodm_python_files)

# Under the install prefix, always (a DESTDIR staging too), as lib/python3.X/dist-packages (or
# site-packages where the interpreter calls it that): for the prefix /usr/local on Debian, the
# folder its python3 searches; for any other prefix, the folder to put on PYTHONPATH
# (docs/python.md). A relative path: install() puts it under --prefix, not where configure ran.
if(NOT EODM_INSTALL_PYTHONDIR)
  execute_process(
    COMMAND ${Python_EXECUTABLE} -c "import sys, sysconfig; print('lib/python%d.%d/%s' % (sys.version_info[0], sys.version_info[1], 'dist-packages' if sysconfig.get_path('platlib').endswith('dist-packages') else 'site-packages'))"
    OUTPUT_VARIABLE EODM_INSTALL_PYTHONDIR OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
set(EODM_INSTALL_PYTHONDIR "${EODM_INSTALL_PYTHONDIR}" CACHE STRING
    "Where cmake --install puts the eodm package, relative to the install prefix")
install(TARGETS eodm_python LIBRARY DESTINATION ${EODM_INSTALL_PYTHONDIR}/eodm COMPONENT python)
install(FILES ${EODM_PYTHON_FILES} DESTINATION ${EODM_INSTALL_PYTHONDIR}/eodm COMPONENT python)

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
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
                     --ignore=${CMAKE_CURRENT_SOURCE_DIR}/tests/test_atlas_dask.py)
    set_tests_properties(Python.Module PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;EODM_SHARED_DIR=${EODM_SHARED_DIR};EODMC=$<$<TARGET_EXISTS:eodmc>:$<TARGET_FILE:eodmc>>")
  endif()
  # eodm.atlas.build on Dask (docs/atlas.md, "Dask"): with Debian's interpreter, whose
  # python3-distributed an interpreter of its own (pyenv's) lacks; of the module's ABI (3.11 both
  # here). Skipped, with the reason, where it cannot import distributed or pytest.
  if(EXISTS /usr/bin/python3)
    set(EODM_DASK_PYTHON_DEFAULT /usr/bin/python3)
  else()
    set(EODM_DASK_PYTHON_DEFAULT ${Python_EXECUTABLE})
  endif()
  set(EODM_DASK_PYTHON "${EODM_DASK_PYTHON_DEFAULT}" CACHE FILEPATH
      "The interpreter with python3-distributed that runs the Dask atlas test (Python.AtlasDask)")
  execute_process(COMMAND ${EODM_DASK_PYTHON} -c "import pytest, numpy" RESULT_VARIABLE EODM_DASK_PYTEST_MISSING
                  OUTPUT_QUIET ERROR_QUIET)
  if(EODM_DASK_PYTEST_MISSING)
    add_test(NAME Python.AtlasDask COMMAND ${CMAKE_COMMAND} -E echo
             "eodm-dask-skipped: ${EODM_DASK_PYTHON} has no pytest or numpy (Debian: python3-pytest python3-numpy)")
  else()
    add_test(NAME Python.AtlasDask
             COMMAND ${EODM_DASK_PYTHON} -m pytest -q -rs -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_atlas_dask.py)
    set_tests_properties(Python.AtlasDask PROPERTIES TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;EODM_SHARED_DIR=${EODM_SHARED_DIR};EODMC=$<$<TARGET_EXISTS:eodmc>:$<TARGET_FILE:eodmc>>")
  endif()
  set_tests_properties(Python.AtlasDask PROPERTIES SKIP_REGULAR_EXPRESSION "eodm-dask-skipped:")
endif()
