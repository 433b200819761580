find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# longjump_add_test(NAME [CLI] SOURCES ... LIBS ...): one GoogleTest binary, its tests
# discovered into CTest. Tests read recordings from LONGJUMP_SHARED_DATA_DIR and
# GTEST_SKIP() with a message where it is absent; SKIP_REGULAR_EXPRESSION makes CTest count
# those as skipped, not passed (scripts/test.sh prints how many and why). CLI: the tests
# run the `longjump` executable (tests/support/cli.hpp), so the binary gets its path in
# LONGJUMP_CLI and depends on it; the other binaries build without the CLI.
function(longjump_add_test name)
  cmake_parse_arguments(ARG "CLI" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} longjump_common longjump_deps
    GTest::gtest GTest::gtest_main GTest::gmock longjump_warnings)
  target_compile_definitions(${name} PRIVATE
    LONGJUMP_SHARED_DATA_DIR="${LONGJUMP_SHARED_DATA}"
    LONGJUMP_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  if(ARG_CLI)
    target_compile_definitions(${name} PRIVATE LONGJUMP_CLI="$<TARGET_FILE:longjump>")
    add_dependencies(${name} longjump)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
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

# The figures of a results folder (scripts/plot_experiment.py) on synthetic folders made from
# `longjump simulate`: Debian's python3 with numpy and matplotlib; exit status 77 (skipped)
# when they are absent.
if(EXISTS /usr/bin/python3)
  add_test(NAME plot_experiment
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_plot_experiment.py
            $<TARGET_FILE:longjump>)
  set_tests_properties(plot_experiment PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77
    LABELS scripts)
endif()
