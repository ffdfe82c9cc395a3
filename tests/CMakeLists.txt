find_package(GTest REQUIRED)
include(GoogleTest)

# Shared test helpers (random crowds, brute-force references) are written once, here.
add_library(dynchan_testkit STATIC testkit/testkit.cpp testkit/reference_path.cpp testkit/funnel_channels.cpp
                               testkit/speed_plan_cases.cpp)
target_include_directories(dynchan_testkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dynchan_testkit PUBLIC dynchan::core dynchan::trials GTest::gtest)

# dynchan_add_test(name SOURCES ... [DEPS ...] [USES_CLI]): USES_CLI tests run the dynchan executable,
# whose path they get in DYNCHAN_EXE; every test gets DYNCHAN_SOURCE_DIR.
function(dynchan_add_test name)
  cmake_parse_arguments(ARG "USES_CLI" "" "SOURCES;DEPS" ${ARGN})
  if(ARG_USES_CLI AND NOT TARGET dynchan)
    message(STATUS "dynchan: ${name} runs the CLI, which is not built (DYNCHAN_BUILD_CLI=OFF): skipped")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE dynchan_testkit GTest::gtest_main ${ARG_DEPS})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  set(props ENVIRONMENT "DYNCHAN_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(ARG_USES_CLI)
    add_dependencies(${name} dynchan)
    # Not a second ENVIRONMENT list entry: gtest_discover_tests (CMake 3.25) splits it into two properties.
    list(APPEND props ENVIRONMENT_MODIFICATION "DYNCHAN_EXE=set:$<TARGET_FILE:dynchan>")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

dynchan_add_test(test_gates SOURCES gates/test_gates.cpp)
dynchan_add_test(test_triangulation SOURCES triangulation/test_triangulation.cpp)
dynchan_add_test(test_funnel SOURCES funnel/test_funnel_path.cpp funnel/test_funnel_regressions.cpp
                 funnel/test_funnel_properties.cpp funnel/test_consistency.cpp funnel/test_path_checks.cpp
                 funnel/test_sampling.cpp funnel/test_reference_path.cpp)
dynchan_add_test(test_search SOURCES search/test_speed_profile.cpp search/test_timed_astar.cpp search/test_speed_plan.cpp
                 search/test_speed_plan_optimality.cpp)
dynchan_add_test(test_planner SOURCES planner/test_plan.cpp planner/test_plan_properties.cpp planner/test_channel_planner.cpp
                 planner/test_path_timing.cpp planner/test_passing_rounds.cpp planner/test_exit_circles.cpp
                 planner/test_alternatives.cpp planner/test_standing_gates.cpp)
dynchan_add_test(test_io SOURCES io/test_scene_json.cpp io/test_atomic_file.cpp DEPS dynchan::io)
dynchan_add_test(test_cli SOURCES cli/test_cli.cpp cli/test_sim_cli.cpp USES_CLI DEPS nlohmann_json::nlohmann_json)
dynchan_add_test(test_datasets SOURCES datasets/test_dataset.cpp datasets/test_readers.cpp
                 DEPS dynchan::datasets nlohmann_json::nlohmann_json)
dynchan_add_test(test_sim_parts SOURCES sim/test_robot.cpp sim/test_pure_pursuit.cpp sim/test_synthetic_crowd.cpp DEPS dynchan::sim)
dynchan_add_test(test_render SOURCES render/test_svg.cpp DEPS dynchan::render dynchan::io)
dynchan_add_test(test_trial SOURCES trials/test_trial.cpp sim/test_prediction.cpp trials/test_collision_class.cpp
                 planners/test_safe_channel_planner.cpp DEPS dynchan::trials)
dynchan_add_test(test_oracle SOURCES trials/test_oracle.cpp DEPS dynchan::trials)
dynchan_add_test(test_baselines SOURCES planners/test_baselines.cpp planners/test_planner_conformance.cpp planners/test_planner_prediction.cpp
                 DEPS dynchan::trials)
dynchan_add_test(test_evasion SOURCES planners/test_evasion.cpp planners/test_drivable_start.cpp planners/test_motion_search.cpp DEPS dynchan::planners)
dynchan_add_test(test_robustness SOURCES robustness/test_hostile.cpp robustness/test_sim_robustness.cpp
                 robustness/test_regressions.cpp
                 DEPS dynchan::trials dynchan::io dynchan::datasets)
dynchan_add_test(test_cli_edges SOURCES cli/test_cli_edges.cpp USES_CLI)
dynchan_add_test(test_stats SOURCES util/test_stats.cpp)
dynchan_add_test(test_bench SOURCES bench/test_experiments.cpp bench/test_report.cpp bench/test_episode.cpp DEPS dynchan::bench)
dynchan_add_test(test_bench_cli SOURCES cli/test_bench_cli.cpp USES_CLI DEPS dynchan::bench nlohmann_json::nlohmann_json)
dynchan_add_test(test_replay_browser SOURCES replay/test_replay_browser.cpp USES_CLI DEPS nlohmann_json::nlohmann_json)

# The installed package: find_package(dynchan) from a project outside the tree (README, "Library").
# Not in a sanitized build, whose libraries only link into sanitized programs.
if(NOT DYNCHAN_SANITIZE AND DYNCHAN_INSTALL)
  add_test(NAME InstalledPackage.BuildsAndRunsAConsumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${PROJECT_BINARY_DIR}/install-check -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.cmake)
endif()

# scripts/fuzz_timeline.sh, which docs/robustness.md uses to read the long fuzzing runs' logs.
add_test(NAME Scripts.FuzzTimelineReadsALibFuzzerLog
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_fuzz_timeline.sh ${PROJECT_SOURCE_DIR}/scripts/fuzz_timeline.sh)

# The fuzz corpora (fuzz/corpus/<target>/: the seeds, the inputs that once failed, and what the long
# fuzzing runs grew) replayed through each target's checks without libFuzzer (fuzz/replay_main.cpp),
# so that every input stays a regression test in every build, the sanitized one included
# (docs/robustness.md). fuzz_plan_binary reads its bytes with clang's header-only
# FuzzedDataProvider.h (package clang, installed by scripts/setup.sh): only that header is put on
# the include path, not clang's directory of compiler headers. Without it (or with
# -DDYNCHAN_FUZZED_DATA_PROVIDER=none) that one replay is not built; the others are.
if(NOT DEFINED DYNCHAN_FUZZED_DATA_PROVIDER)
  file(GLOB dynchan_fdp_headers /usr/lib/llvm-*/lib/clang/*/include/fuzzer/FuzzedDataProvider.h)
  if(dynchan_fdp_headers)
    list(GET dynchan_fdp_headers -1 dynchan_fdp)
    set(DYNCHAN_FUZZED_DATA_PROVIDER ${dynchan_fdp} CACHE FILEPATH "clang's FuzzedDataProvider.h, for the fuzz_plan_binary replay")
  endif()
endif()
set(dynchan_replayed ${DYNCHAN_FUZZERS})
if(DYNCHAN_FUZZED_DATA_PROVIDER AND EXISTS "${DYNCHAN_FUZZED_DATA_PROVIDER}")
  configure_file(${DYNCHAN_FUZZED_DATA_PROVIDER} ${CMAKE_CURRENT_BINARY_DIR}/fdp/fuzzer/FuzzedDataProvider.h COPYONLY)
else()
  message(STATUS "dynchan: clang's FuzzedDataProvider.h not found (install clang: scripts/setup.sh): "
                 "FuzzCorpus.fuzz_plan_binary is not built")
  list(REMOVE_ITEM dynchan_replayed fuzz_plan_binary)
endif()
foreach(name IN LISTS dynchan_replayed)
  set(replay replay_${name})
  add_executable(${replay} ${PROJECT_SOURCE_DIR}/fuzz/${name}.cpp ${PROJECT_SOURCE_DIR}/fuzz/replay_main.cpp)
  target_include_directories(${replay} PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
  target_include_directories(${replay} SYSTEM PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/fdp)
  target_link_libraries(${replay} PRIVATE dynchan_testkit dynchan::io dynchan::datasets)
  target_compile_options(${replay} PRIVATE -Wall -Wextra)
  add_test(NAME FuzzCorpus.${name} COMMAND ${replay} ${PROJECT_SOURCE_DIR}/fuzz/corpus/${name})
endforeach()

# The Python module (python/): its pytest files under tests/python, one CTest test each, run with
# the interpreter the module was built for and the build tree's package on PYTHONPATH.
if(TARGET dynchan_python AND TARGET dynchan)
  file(GLOB dynchan_pytests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(file IN LISTS dynchan_pytests)
    get_filename_component(stem ${file} NAME_WE)
    add_test(NAME Python.${stem}
             COMMAND ${DYNCHAN_PYTHON} -m pytest -q -p no:cacheprovider ${file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(Python.${stem} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${DYNCHAN_PYTHON_BUILD_DIR};DYNCHAN_SOURCE_DIR=${PROJECT_SOURCE_DIR};DYNCHAN_EXE=$<TARGET_FILE:dynchan>;DYNCHAN_BUILD_DIR=${PROJECT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
