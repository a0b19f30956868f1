cmake_minimum_required(VERSION 3.25)
project(pfwheel VERSION 0.1.0 LANGUAGES CXX C)

# ---- Options (project-prefixed, see CMakePresets.json) ----------------------
option(PFW_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(PFW_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(PFW_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ---- Dependencies: Debian bookworm packages only -----------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
# Bullet: the rig links Debian's double-precision build (src/rig/CMakeLists.txt).
find_package(Bullet REQUIRED)

# ---- Common compile flags ----------------------------------------------------
add_library(pfw_flags INTERFACE)
target_compile_options(pfw_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  # Bitwise determinism: the compiler may not fuse a*b+c into an FMA on its own
  # (the result would then depend on the target and optimisation level).
  -ffp-contract=off)
# GCC 12 misfires -Wrestrict and -Wmaybe-uninitialized on std::string copies
# at -O2 (GCC PRs 105329, 107138): false positives, fixed in GCC 13.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(pfw_flags INTERFACE -Wno-restrict -Wno-maybe-uninitialized)
endif()
if(PFW_WARNINGS_AS_ERRORS)
  target_compile_options(pfw_flags INTERFACE -Werror)
endif()
if(PFW_SANITIZE)
  target_compile_options(pfw_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(pfw_flags INTERFACE -fsanitize=address,undefined)
endif()

# ---- Code version (git describe) baked into every output file ----------------
find_package(Git QUIET)
add_custom_target(pfw_version_header
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/pfw/version.hpp
          -DGIT=${GIT_EXECUTABLE} -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/pfw/version.hpp)

add_subdirectory(kernels)
add_subdirectory(src)

if(PFW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
