# Warnings for our own targets only (hpmseis_warnings), never for system headers; the build
# is kept free of them (HPMSEIS_WERROR=ON turns them into errors).
add_library(hpmseis_warnings INTERFACE)
target_compile_options(hpmseis_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
option(HPMSEIS_WERROR "Treat warnings as errors" OFF)
if(HPMSEIS_WERROR)
  target_compile_options(hpmseis_warnings INTERFACE -Werror)
endif()

# Bitwise reproducibility for any thread count: no fused multiply-add contraction, so the
# vectorised body and its scalar remainder loop round identically; no -ffast-math anywhere.
add_compile_options(-ffp-contract=off)
if(HPMSEIS_NATIVE)
  add_compile_options(-march=native)
endif()

# Fuzzing (scripts/fuzz.sh): every library gets libFuzzer's coverage instrumentation and the
# address and undefined-behaviour sanitizers, which abort on the first report.
if(HPMSEIS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HPMSEIS_FUZZ needs clang (libFuzzer): CXX=clang++-14 CC=clang-14 cmake ...")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
