# Vista: real-time multimodal volume renderer for radiation treatment planning and tracked ultrasound.
cmake_minimum_required(VERSION 3.25)
project(vista VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(VISTA_WERROR "Treat compiler warnings as errors" OFF)
option(VISTA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VISTA_TSAN "Build with ThreadSanitizer (the threaded link and real-time tests)" OFF)
option(VISTA_BUILD_TESTS "Build the test suite" ON)
option(VISTA_FUZZ "Build libFuzzer targets (clang)" OFF)
option(VISTA_BUILD_BENCH "Build benchmarks" ON)

# The instruction set every build assumes: x86-64-v2 (SSE4.2, POPCNT; CPUs since 2009) gives
# the scalar paths single-instruction floor and popcount, a tenth of an isosurface frame, and
# rounds exactly as the baseline does (no FMA contraction). Wider SIMD is chosen at run time.
set(VISTA_ARCH "x86-64-v2" CACHE STRING "-march for x86-64 builds (empty: the compiler's default)")
if(VISTA_ARCH AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=${VISTA_ARCH})
endif()

add_library(vista_warnings INTERFACE)
target_compile_options(vista_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                -Wno-sign-conversion -Wnon-virtual-dtor)
if(VISTA_WERROR)
  target_compile_options(vista_warnings INTERFACE -Werror)
endif()
if(VISTA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(VISTA_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

if(VISTA_FUZZ)
  # Coverage for libFuzzer in every library the fuzzers reach; the fuzzers add the driver.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SDL2 REQUIRED)
find_package(DCMTK REQUIRED CONFIG)
find_package(ZLIB REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
# Dear ImGui from Debian's libimgui-dev: the core and the SDL2 platform backend in libimgui.a.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET GLOBAL imgui)

add_subdirectory(core)
add_subdirectory(render)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(recon)
add_subdirectory(drivers)
add_subdirectory(mocks)
add_subdirectory(firmware-host)

if(VISTA_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(VISTA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
