# The compiler library: everything that reads maps and builds .eodm files; installed as the
# package's component "compiler". Its public headers, include/eodmc/, are the front door
# (eodmc.hpp) and the types it takes and returns; the stages' headers live beside their sources
# in src/ and are not installed. The runtime never links it, nor liboctomap, which only this
# library uses (for .bt/.ot input and OcTrees).
add_library(eodm_compiler
  src/atlas_builder.cpp
  src/atlas_directory.cpp
  src/atlas_plan.cpp
  src/atlas_plan_make.cpp
  src/atlas_plan_tile.cpp
  src/atlas_streamed_build.cpp
  src/atlas_sources.cpp
  src/atlas_sync.cpp
  src/atlas_tile_digest.cpp
  src/atlas_tiling.cpp
  src/eodmc.cpp
  src/option_table.cpp
  src/input_checks.cpp
  src/temporary_file.cpp
  src/lin_reader.cpp
  src/lin_writer.cpp
  src/map_input.cpp
  src/memory_budget.cpp
  src/memory_watch.cpp
  src/binary_octree.cpp
  src/octomap_file.cpp
  src/octomap_reader.cpp
  src/pcd_header.cpp
  src/pcd_reader.cpp
  src/tile_buckets.cpp
  src/cloud_voxels.cpp
  src/point_cloud_input.cpp
  src/grid_input.cpp
  src/octree.cpp
  src/png_image.cpp
  src/box_nodes.cpp
  src/black_box_merger.cpp
  src/region_builder.cpp
  src/eodm_builder.cpp
  src/leaf_index_builder.cpp
  src/lower_grid_builder.cpp
  src/unit_encoder.cpp
  src/euclidean_lists.cpp
  src/compiled_map.cpp
  src/map_rebuild.cpp
  src/map_file_io.cpp)
target_include_directories(eodm_compiler PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(eodm_compiler PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(eodm_compiler PUBLIC eodm::format)
# The atlas writers read the manifests they update, gc and copy with the runtime's checks.
target_link_libraries(eodm_compiler PRIVATE eodm::runtime)
find_package(Threads REQUIRED)
target_link_libraries(eodm_compiler PRIVATE Threads::Threads)
find_package(PNG REQUIRED)
target_link_libraries(eodm_compiler PRIVATE PNG::PNG)
find_package(zstd CONFIG REQUIRED)
target_link_libraries(eodm_compiler PRIVATE zstd::libzstd_shared)
# binary_compressed point clouds are LZF blocks: Debian's liblzf (<lzf.h>).
find_package(liblzf CONFIG REQUIRED)
target_link_libraries(eodm_compiler PRIVATE liblzf::liblzf)
find_package(octomap REQUIRED)
target_include_directories(eodm_compiler SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(eodm_compiler PRIVATE ${OCTOMAP_LIBRARIES})
set_target_properties(eodm_compiler PROPERTIES EXPORT_NAME compiler)
add_library(eodm::compiler ALIAS eodm_compiler)

# The stages' headers too, for what is built in this tree and drives the stages one by one: the
# eodmc tools, the unit tests, the benchmarks, the fuzzers, the Python module. Never installed
# or exported: an embedder has the front door.
add_library(eodm_compiler_internals INTERFACE)
target_include_directories(eodm_compiler_internals INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(eodm_compiler_internals INTERFACE eodm_compiler)
add_library(eodm::compiler_internals ALIAS eodm_compiler_internals)

# The command line: main.cpp plus one file per subcommand, each registering itself (see
# tools/eodmc/command.hpp); docs/cli.md describes them. A new subcommand is a new file here.
find_package(CLI11 CONFIG REQUIRED)
add_executable(eodmc
  tools/eodmc/main.cpp
  tools/eodmc/atlas_command.cpp
  tools/eodmc/atlas_plan_runs.cpp
  tools/eodmc/atlas_read_runs.cpp
  tools/eodmc/atlas_sync_runs.cpp
  tools/eodmc/atlas_write_runs.cpp
  tools/eodmc/build_command.cpp
  tools/eodmc/command_line_mistakes.cpp
  tools/eodmc/convert_command.cpp
  tools/eodmc/http_request.cpp
  tools/eodmc/info_command.cpp
  tools/eodmc/input_files.cpp
  tools/eodmc/install_command.cpp
  tools/eodmc/local_http_server.cpp
  tools/eodmc/map_proof.cpp
  tools/eodmc/output_file.cpp
  tools/eodmc/pack_command.cpp
  tools/eodmc/query_command.cpp
  tools/eodmc/query_input.cpp
  tools/eodmc/render_command.cpp
  tools/eodmc/sphere_query.cpp
  tools/eodmc/unpack_command.cpp
  tools/eodmc/verify_command.cpp
  tools/eodmc/view_atlas.cpp
  tools/eodmc/view_command.cpp)
target_link_libraries(eodmc PRIVATE eodm::compiler_internals eodm::runtime CLI11::CLI11)
# `eodmc view` serves the page and the WebAssembly module: installed, from where web/CMakeLists.txt
# installs them (EODM_INSTALL_WEBDIR), found relative to the installed binary, so that a prefix
# works without the build tree and wherever it is moved; else from the build tree, where
# web/build.sh makes them.
file(RELATIVE_PATH EODM_WEB_DIR_FROM_BINARY "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/eodm/web")
target_compile_definitions(eodmc PRIVATE EODMC_VERSION="${PROJECT_VERSION}" EODM_WEB_DIR="${CMAKE_BINARY_DIR}/web"
                                         EODM_WEB_DIR_FROM_BINARY="${EODM_WEB_DIR_FROM_BINARY}")
# `eodmc query --robot` when eodm::robot was built (robot/: urdfdom and Eigen found); without it
# eodmc still builds and --robot says what is missing.
if(TARGET eodm_robot)
  target_sources(eodmc PRIVATE tools/eodmc/robot_query.cpp)
  target_link_libraries(eodmc PRIVATE eodm::robot)
  target_compile_definitions(eodmc PRIVATE EODMC_WITH_ROBOT)
endif()
