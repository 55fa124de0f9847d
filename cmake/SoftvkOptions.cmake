# Target-scoped build settings shared by every softvk target.
# softvk_configure_target(<target>) applies warnings, floating-point policy
# and sanitizers; nothing here touches CMAKE_CXX_FLAGS.

add_library(softvk_build_options INTERFACE)
target_compile_features(softvk_build_options INTERFACE cxx_std_20)
# Floating-point contraction is off everywhere: where fusing is intended the
# code calls std::fma, so results do not depend on the compiler or the CPU.
target_compile_options(softvk_build_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -ffp-contract=off
  $<$<BOOL:${SOFTVK_WARNINGS_AS_ERRORS}>:-Werror>)

# Instruction set: the rasterizer and shaders are written as plain lane loops
# that the compiler vectorizes, and std::fma must be an instruction, not a
# libm call. Results do not depend on this setting (no contraction, std::fma
# is exact either way); only speed does. softvk checks at device creation
# that the CPU has what the build assumes.
set(SOFTVK_ARCH "x86-64-v3" CACHE STRING
    "Target ISA passed to -march: x86-64-v3 (AVX2, FMA; the default), x86-64-v4 (AVX-512), native, or empty for the compiler's baseline")
if(NOT SOFTVK_ARCH STREQUAL "")
  target_compile_options(softvk_build_options INTERFACE -march=${SOFTVK_ARCH})
elseif(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Without AVX, GCC warns that 32-byte vector arguments change the ABI;
  # every softvk object is built with the same flags, so nothing mixes them.
  target_compile_options(softvk_build_options INTERFACE -Wno-psabi)
endif()

if(SOFTVK_SANITIZE STREQUAL "address")
  target_compile_options(softvk_build_options INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(softvk_build_options INTERFACE -fsanitize=address,undefined)
elseif(SOFTVK_SANITIZE STREQUAL "fuzzer")
  # libFuzzer builds (clang): coverage for the fuzzer plus ASan and UBSan.
  target_compile_options(softvk_build_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(softvk_build_options INTERFACE -fsanitize=address,undefined)
elseif(SOFTVK_SANITIZE STREQUAL "thread")
  target_compile_options(softvk_build_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(softvk_build_options INTERFACE -fsanitize=thread)
elseif(NOT SOFTVK_SANITIZE STREQUAL "")
  message(FATAL_ERROR "SOFTVK_SANITIZE must be empty, 'address', 'thread' or 'fuzzer', not '${SOFTVK_SANITIZE}'")
endif()

function(softvk_configure_target target)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:softvk_build_options>)
endfunction()

# The rendering code (pipeline stages, the driver, and scene/, where the
# shader functors are instantiated) is built with -O3 in optimized builds:
# more inlining of the lane templates and loop vectorization than -O2.
function(softvk_optimize_hot target)
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)
endfunction()

