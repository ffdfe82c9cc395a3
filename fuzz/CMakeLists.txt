# libFuzzer targets (clang only), built when DYNCHAN_BUILD_FUZZERS=ON. The top-level CMakeLists
# instruments every library for them (fuzz/instrument.cmake). Run them with scripts/fuzz.sh;
# docs/robustness.md says what was run and found.
foreach(name IN LISTS DYNCHAN_FUZZERS)
  # testkit.cpp: describe() prints a failing scene as `dynchan plan` JSON.
  add_executable(${name} ${name}.cpp ${PROJECT_SOURCE_DIR}/tests/testkit/testkit.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE dynchan::core dynchan::io dynchan::datasets)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
