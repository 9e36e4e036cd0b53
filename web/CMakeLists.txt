# The viewer's WebAssembly runtime and page (web/build.sh) into ${CMAKE_BINARY_DIR}/web, where
# `eodmc view` finds them, when emscripten is installed (Debian: emscripten).
find_program(EODM_EMXX em++)
if(EODM_EMXX)
  file(GLOB EODM_WEB_PAGE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page/*)
  file(GLOB EODM_RUNTIME_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/runtime/src/*.cpp
       ${PROJECT_SOURCE_DIR}/runtime/src/*.hpp ${PROJECT_SOURCE_DIR}/runtime/include/eodm/*.hpp
       ${PROJECT_SOURCE_DIR}/runtime/include/eodm/detail/*.hpp ${PROJECT_SOURCE_DIR}/format/include/eodm/*.hpp
       ${PROJECT_SOURCE_DIR}/robot/src/*.cpp ${PROJECT_SOURCE_DIR}/robot/include/eodm/robot/*.hpp)
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/web/eodm_wasm.wasm ${CMAKE_BINARY_DIR}/web/eodm_wasm.js
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build.sh ${CMAKE_BINARY_DIR}/web
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/build.sh ${CMAKE_CURRENT_SOURCE_DIR}/src/eodm_wasm.cpp ${EODM_WEB_PAGE}
            ${EODM_RUNTIME_SOURCES}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMENT "The runtime in WebAssembly and the viewer page (web/build.sh)")
  add_custom_target(eodm_web ALL DEPENDS ${CMAKE_BINARY_DIR}/web/eodm_wasm.wasm)
  # Installed where an installed eodmc looks for them (compiler/CMakeLists.txt): what it serves.
  if(EODM_INSTALL)
    install(FILES ${CMAKE_BINARY_DIR}/web/eodm_wasm.js ${CMAKE_BINARY_DIR}/web/eodm_wasm.wasm
                  ${CMAKE_CURRENT_SOURCE_DIR}/page/index.html ${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.js
                  ${CMAKE_CURRENT_SOURCE_DIR}/page/orbit_view.js ${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.css
            DESTINATION ${EODM_INSTALL_WEBDIR} COMPONENT viewer)
  endif()
else()
  message(STATUS "em++ not found (Debian: emscripten): the viewer's WebAssembly module is not built")
endif()
