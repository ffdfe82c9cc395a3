cmake_minimum_required(VERSION 3.25)
# The version lives here only; the code reads it from the generated dynchan/version.hpp.
project(dynchan VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Dynamic Channel crowd-navigation planner and benchmark")

option(DYNCHAN_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(DYNCHAN_BUILD_BENCHMARKS "Build the Google Benchmark targets" ${PROJECT_IS_TOP_LEVEL})
option(DYNCHAN_BUILD_CLI "Build the dynchan command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(DYNCHAN_INSTALL "Install the libraries, headers, CMake package and the CLI" ${PROJECT_IS_TOP_LEVEL})
option(DYNCHAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DYNCHAN_BUILD_FUZZERS "Build the libFuzzer targets under fuzz/ (clang; instruments every library)" OFF)
option(DYNCHAN_BUILD_PYTHON "Build the Python module (python/) when Python's headers and pybind11 are found" ${PROJECT_IS_TOP_LEVEL})
set(DYNCHAN_PYTHON /usr/bin/python3 CACHE FILEPATH "The Python the module is built for (Debian's)")

if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(DYNCHAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(DYNCHAN_BUILD_FUZZERS)
  include(fuzz/instrument.cmake)
endif()
# The libFuzzer targets (fuzz/<name>.cpp, corpus fuzz/corpus/<name>/): built by fuzz/ when
# DYNCHAN_BUILD_FUZZERS=ON, and their corpora replayed by tests/ in every build.
set(DYNCHAN_FUZZERS fuzz_scene_json fuzz_plan_binary fuzz_biwi fuzz_ucy fuzz_text_tracks)

find_package(CGAL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/dynchan/version.hpp @ONLY)

# One static library per layer, in the order data flows; dynchan::core bundles the planner.
function(dynchan_add_layer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(dynchan_${name} STATIC ${ARG_SOURCES})
  add_library(dynchan::${name} ALIAS dynchan_${name})
  target_include_directories(dynchan_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_compile_options(dynchan_${name} PRIVATE -Wall -Wextra -Wpedantic)
  # The headers are C++20: whoever links a layer compiles as C++20 too (a parent project, an installed copy).
  target_compile_features(dynchan_${name} PUBLIC cxx_std_20)
  # No code reads errno after a math function, so sqrt() need not keep its errno path: one
  # instruction instead of a test and a call, the same correctly rounded results (2-3% fewer
  # instructions per plan(), docs/performance.md).
  target_compile_options(dynchan_${name} PRIVATE -fno-math-errno)
  # Installed as dynchan::<layer>, the name the build tree's alias gives it.
  set_target_properties(dynchan_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  if(ARG_DEPS)
    target_link_libraries(dynchan_${name} PUBLIC ${ARG_DEPS})
  endif()
  if(ARG_PRIVATE_DEPS)
    target_link_libraries(dynchan_${name} PRIVATE ${ARG_PRIVATE_DEPS})
  endif()
endfunction()

dynchan_add_layer(triangulation SOURCES src/triangulation/triangulation.cpp PRIVATE_DEPS CGAL::CGAL)
dynchan_add_layer(gates SOURCES src/gates/gates.cpp)
# The range check behind every config's field table (config/config_fields.hpp), below every layer that has a config.
dynchan_add_layer(config SOURCES src/config/config_fields.cpp)
# The funnel by stage: tangents.hpp (tangents of unequal circles), funnel_chain (the funnel proper),
# circle_grid and tightener, consistency (make_circles_consistent), path_assembly (funnel_path),
# path_checks, sampling.
dynchan_add_layer(funnel SOURCES src/funnel/funnel_chain.cpp src/funnel/circle_grid.cpp src/funnel/tightener.cpp
                                 src/funnel/consistency.cpp src/funnel/path_assembly.cpp src/funnel/path_checks.cpp
                                 src/funnel/sampling.cpp)
# The speed planner by stage: speed_plan (config, grid, plan()), speed_plan_problem (the path, the reach,
# the free cells), speed_plan_sweep (the bitset sweep and the choice), speed_plan_profile.
dynchan_add_layer(search SOURCES src/search/speed_profile.cpp src/search/timed_astar.cpp src/search/speed_plan.cpp
                                 src/search/speed_plan_problem.cpp src/search/speed_plan_sweep.cpp
                                 src/search/speed_plan_profile.cpp
                  DEPS dynchan::triangulation dynchan::gates dynchan::config)
# plan() and its stages: vertices, channel_circles, channel_path (the candidate choice and the
# funnel stage), beside (pedestrians beside the channel), repair.
dynchan_add_layer(planner SOURCES src/planner/config.cpp src/planner/path_timing.cpp src/planner/plan.cpp
                                  src/planner/vertices.cpp src/planner/channel_circles.cpp src/planner/channel_path.cpp
                                  src/planner/beside.cpp src/planner/repair.cpp src/planner/passing_times.cpp
                  src/planner/exit.cpp
                  src/planner/predicted_crowd.cpp
                  DEPS dynchan::search dynchan::funnel)
dynchan_add_layer(scenes SOURCES src/scenes/random_scene.cpp DEPS dynchan::planner)
add_library(dynchan_core INTERFACE)
add_library(dynchan::core ALIAS dynchan_core)
set_target_properties(dynchan_core PROPERTIES EXPORT_NAME core)
target_link_libraries(dynchan_core INTERFACE dynchan::planner dynchan::scenes)

# File formats live outside the core.
dynchan_add_layer(io SOURCES src/io/scene_json.cpp src/io/atomic_file.cpp DEPS dynchan::core nlohmann_json::nlohmann_json)
dynchan_add_layer(render SOURCES src/render/svg.cpp DEPS dynchan::core)

# --- simulation layer: datasets (pedestrian tracks and their readers) ---
dynchan_add_layer(datasets SOURCES src/datasets/dataset.cpp src/datasets/readers.cpp DEPS dynchan::core)

# --- simulation layer: the world the robot drives in (robot model, controller, crowds, prediction) ---
dynchan_add_layer(sim SOURCES src/sim/robot.cpp src/sim/pure_pursuit.cpp src/sim/synthetic_crowd.cpp src/sim/crowd_source.cpp
                              src/sim/prediction.cpp
                  DEPS dynchan::core dynchan::datasets)

# --- the planners: the Planner interface, the registry, dc, dc-paper, dc-static, gvo, wait-and-go,
# orca, social-force and velocity tracking; they steer the world's robot ---
dynchan_add_layer(planners SOURCES src/planners/planner.cpp src/planners/registry.cpp src/planners/dc_planner.cpp
                                   src/planners/safe_channel_planner.cpp src/planners/evasion.cpp src/planners/motion_search.cpp src/planners/drivable_start.cpp src/planners/dc_static.cpp
                                   src/planners/velocity_tracking.cpp src/planners/gvo.cpp src/planners/wait_and_go.cpp
                                   src/planners/orca.cpp src/planners/social_force.cpp
                  DEPS dynchan::sim)

# --- the trials: a planner (or the oracle) driven through a crowd and scored, the collision classes,
# and trials by the planner's name ---
dynchan_add_layer(trials SOURCES src/trials/trial.cpp src/trials/collision_class.cpp src/trials/oracle.cpp
                                 src/trials/named_trials.cpp
                  DEPS dynchan::planners Threads::Threads)

# Result files (CSV, JSON with provenance) sit on top of the trials. The commit they name is
# read at every build (cmake/git_commit.cmake), not when the build tree was configured.
find_package(Git QUIET)
set(DYNCHAN_GIT_COMMIT_SOURCE ${PROJECT_BINARY_DIR}/generated/git_commit.cpp)
add_custom_target(dynchan_git_commit
                  COMMAND ${CMAKE_COMMAND} -DGIT=${GIT_EXECUTABLE} -DSRC=${PROJECT_SOURCE_DIR}
                          -DOUT=${DYNCHAN_GIT_COMMIT_SOURCE} -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
                  BYPRODUCTS ${DYNCHAN_GIT_COMMIT_SOURCE}
                  COMMENT "Reading the git commit for result provenance" VERBATIM)
dynchan_add_layer(results SOURCES src/io/results.cpp ${DYNCHAN_GIT_COMMIT_SOURCE}
                  DEPS dynchan::trials nlohmann_json::nlohmann_json)
add_dependencies(dynchan_results dynchan_git_commit)

# The paper's experiments, one file each behind experiment.hpp (comparison, observability, scaling), run as
# resumable cells (experiments, trial_cells, cell_files), merged from shards (merge), reported; and the episode viewer.
dynchan_add_layer(bench SOURCES src/bench/experiments.cpp src/bench/comparison.cpp src/bench/observability.cpp
                                 src/bench/scaling.cpp src/bench/trial_cells.cpp src/bench/cell_files.cpp
                                 src/bench/merge.cpp src/bench/report.cpp src/bench/episode.cpp
                  DEPS dynchan::results dynchan::io)

if(DYNCHAN_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  add_executable(dynchan src/cli/main.cpp src/cli/args.cpp src/cli/plan_command.cpp src/cli/sim_command.cpp src/cli/render_command.cpp
                         src/cli/bench_command.cpp src/cli/replay_command.cpp src/cli/child_process.cpp)
  target_link_libraries(dynchan PRIVATE dynchan::io dynchan::results dynchan::render dynchan::bench CLI11::CLI11)
  target_compile_definitions(dynchan PRIVATE DYNCHAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(dynchan PRIVATE -Wall -Wextra -Wpedantic)
endif()

include(GNUInstallDirs)
# Not with sanitizers or fuzzer instrumentation: an instrumented extension loads only into an
# instrumented interpreter.
if(DYNCHAN_BUILD_PYTHON AND NOT DYNCHAN_SANITIZE AND NOT DYNCHAN_BUILD_FUZZERS)
  add_subdirectory(python)
endif()

if(DYNCHAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(DYNCHAN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(DYNCHAN_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# Installed only when asked (by default at top level): a parent project that adds this one as a
# subdirectory installs what it chooses.
if(DYNCHAN_INSTALL)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# Internal headers are not installed: the search's internals, plan()'s path timing, the tolerances
# and the text and statistics helpers. No installed header includes one (tests/install/check_install.cmake checks).
# Paths under include/dynchan/.
set(DYNCHAN_INTERNAL_HEADERS search/timed_astar.hpp search/speed_profile.hpp planner/path_timing.hpp
                             tolerances.hpp text.hpp stats.hpp)
set(dynchan_internal_excludes)
foreach(header IN LISTS DYNCHAN_INTERNAL_HEADERS)
  string(REPLACE "." "\\." header_regex "/dynchan/${header}$")
  list(APPEND dynchan_internal_excludes REGEX ${header_regex} EXCLUDE)
endforeach()
install(DIRECTORY include/dynchan DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} ${dynchan_internal_excludes})
install(FILES ${PROJECT_BINARY_DIR}/include/dynchan/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dynchan)
# Every layer, so that an installed copy links as the build tree does (README, "Library").
install(TARGETS dynchan_triangulation dynchan_gates dynchan_config dynchan_funnel dynchan_search dynchan_planner dynchan_scenes
                dynchan_core dynchan_io dynchan_render dynchan_datasets dynchan_sim dynchan_planners dynchan_trials
                dynchan_results dynchan_bench
        EXPORT dynchanTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
set(DYNCHAN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/dynchan)
install(EXPORT dynchanTargets NAMESPACE dynchan:: DESTINATION ${DYNCHAN_CMAKE_DIR})
configure_package_config_file(cmake/dynchanConfig.cmake.in ${PROJECT_BINARY_DIR}/dynchanConfig.cmake
                              INSTALL_DESTINATION ${DYNCHAN_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/dynchanConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/dynchanConfig.cmake ${PROJECT_BINARY_DIR}/dynchanConfigVersion.cmake
        DESTINATION ${DYNCHAN_CMAKE_DIR})
if(DYNCHAN_BUILD_CLI)
  install(TARGETS dynchan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
endif()
