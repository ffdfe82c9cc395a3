# Included by the top-level CMakeLists when DYNCHAN_BUILD_FUZZERS=ON, before any target: every
# library is compiled with libFuzzer's coverage instrumentation and AddressSanitizer +
# UndefinedBehaviorSanitizer, so that the fuzzers see (and check) the library code, not just
# themselves. Needs clang (Debian packages clang and libclang-rt-dev, installed by scripts/setup.sh).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DYNCHAN_BUILD_FUZZERS needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer -g)
add_link_options(-fsanitize=address,undefined)
