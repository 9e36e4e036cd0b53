# `cmake --install`: the runtime library and its headers, the format headers, eodmc, an exported
# CMake package (find_package(eodm CONFIG) -> eodm::runtime, eodm::format; COMPONENTS robot ->
# eodm::robot; COMPONENTS compiler -> eodm::compiler) with a version file, and a pkg-config file for the runtime (eodm.pc). docs/embedding.md shows both in use.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS eodm_runtime eodm_format EXPORT eodmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES runtime/include/eodm/eodm.hpp runtime/include/eodm/eodm.h runtime/include/eodm/atlas.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eodm)
install(DIRECTORY format/include/eodm/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eodm FILES_MATCHING PATTERN "*.hpp")
if(TARGET eodmc)
  install(TARGETS eodmc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
# eodm::robot, when built: the package's optional component "robot" (it needs Eigen and urdfdom,
# which the config looks for only then).
set(EODM_EXPORTS_ROBOT OFF)
if(TARGET eodm_robot)
  set(EODM_EXPORTS_ROBOT ON)
  install(TARGETS eodm_robot EXPORT eodmTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY robot/include/eodm/robot DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/eodm)
endif()

set(EODM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/eodm)
install(EXPORT eodmTargets NAMESPACE eodm:: DESTINATION ${EODM_CMAKE_DIR})

# eodm::compiler, when built: the component "compiler" (eodmc/eodmc.hpp), in its own export
# set so that only a project asking for it looks for its dependencies (liboctomap, libpng, zstd).
set(EODM_EXPORTS_COMPILER OFF)
if(TARGET eodm_compiler)
  set(EODM_EXPORTS_COMPILER ON)
  install(TARGETS eodm_compiler EXPORT eodmCompilerTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  # The front door and the types it takes; the stages' headers stay private in compiler/src.
  install(DIRECTORY compiler/include/eodmc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT eodmCompilerTargets NAMESPACE eodm:: DESTINATION ${EODM_CMAKE_DIR})
endif()
configure_package_config_file(cmake/eodmConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/eodmConfig.cmake
  INSTALL_DESTINATION ${EODM_CMAKE_DIR})
# Same major version, and a minor at least the one asked for: the file format's policy too
# (docs/format.md, "Versions").
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/eodmConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/eodmConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/eodmConfigVersion.cmake
  DESTINATION ${EODM_CMAKE_DIR})

# pkg-config: the prefix is found from the .pc file's own place (${pcfiledir}), so the same file
# works wherever `cmake --install --prefix` put the tree.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(EODM_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  set(EODM_PC_LIBDIR "${CMAKE_INSTALL_FULL_LIBDIR}")
  set(EODM_PC_INCLUDEDIR "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
else()
  file(RELATIVE_PATH EODM_PC_UP "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
  set(EODM_PC_PREFIX "\${pcfiledir}/${EODM_PC_UP}")
  set(EODM_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
  set(EODM_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
configure_file(cmake/eodm.pc.in ${CMAKE_CURRENT_BINARY_DIR}/eodm.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/eodm.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# In a ROS 2 workspace (package.xml, docs/embedding.md): the manifest where ROS tools read it, and
# the ament index's entry, so that `ros2 pkg prefix eodm` finds the install as it finds the
# workspace's other packages. Both are inert anywhere else.
install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/eodm)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/ament_index/eodm "")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ament_index/eodm
  DESTINATION ${CMAKE_INSTALL_DATADIR}/ament_index/resource_index/packages)
