# Included by the top-level CMakeLists when DYNCHAN_BUILD_FUZZERS=ON, before any target: every
# library is compiled with libFuzzer's coverage instrumentation and AddressSanitizer +
# UndefinedBehaviorSanitizer, so that the fuzzers see (and check) the library code, not just
# themselves. Needs clang (Debian packages clang and libclang-rt-dev, installed by scripts/setup.sh).
#
# DYNCHAN_FUZZ_ASAN=OFF leaves AddressSanitizer out (coverage and UBSan only): about twice the
# inputs per second, for long coverage runs whose corpus is then replayed in the ASan build
# (docs/robustness.md). scripts/fuzz.sh and CI always use the ASan build.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DYNCHAN_BUILD_FUZZERS needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
option(DYNCHAN_FUZZ_ASAN "Fuzz builds: AddressSanitizer as well as UBSan" ON)
if(DYNCHAN_FUZZ_ASAN)
  set(dynchan_fuzz_sanitizers address,undefined)
else()
  set(dynchan_fuzz_sanitizers undefined)
endif()
add_compile_options(-fsanitize=fuzzer-no-link,${dynchan_fuzz_sanitizers} -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer -g)
add_link_options(-fsanitize=${dynchan_fuzz_sanitizers})
