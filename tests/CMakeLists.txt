find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# longjump_add_test(NAME SOURCES ... LIBS ...): one GoogleTest binary, its tests
# discovered into CTest. Tests read recordings from LONGJUMP_SHARED_DATA_DIR and skip
# with a message where it is absent.
function(longjump_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} longjump_common longjump_deps
    GTest::gtest GTest::gtest_main GTest::gmock longjump_warnings)
  target_compile_definitions(${name} PRIVATE
    LONGJUMP_SHARED_DATA_DIR="${LONGJUMP_SHARED_DATA}"
    LONGJUMP_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}"
    LONGJUMP_CLI="$<TARGET_FILE:longjump>")
  add_dependencies(${name} longjump)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(common)
add_subdirectory(model)
add_subdirectory(dynamics)
add_subdirectory(muscle)
add_subdirectory(ocp)
add_subdirectory(io)
add_subdirectory(experiments)
add_subdirectory(analysis)
add_subdirectory(app)
