# Embedding (docs/embedding.md): the C API from C against a brute-force oracle, and a consumer
# project built against the installed package, through pkg-config, and with add_subdirectory.
enable_language(C)

if(TARGET eodmc)
  add_executable(eodm_c_api_test c_api_test.c)
  target_link_libraries(eodm_c_api_test PRIVATE eodm::runtime)
  set_target_properties(eodm_c_api_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
  add_dependencies(eodm_c_api_test eodmc)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/c_api_work)
  file(MAKE_DIRECTORY ${work})
  add_test(NAME CApi.AgainstOracle COMMAND eodm_c_api_test $<TARGET_FILE:eodmc> ${work})
endif()

# Installs the current build into a scratch prefix, so it needs eodmc and the runtime built. Not
# in sanitizer or fuzzing builds: their installed libraries need the instrumented runtime that a
# plain consumer project does not link; it checks packaging, which those builds do not change.
if(TARGET eodmc AND EODM_INSTALL AND NOT EODM_SANITIZE AND NOT EODM_FUZZ)
  add_test(NAME Embedding.ConsumerProject
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
            ${PROJECT_SOURCE_DIR} ${CMAKE_GENERATOR} ${CMAKE_CURRENT_BINARY_DIR}/consumer_work)
  set_tests_properties(Embedding.ConsumerProject PROPERTIES TIMEOUT 600)
endif()
