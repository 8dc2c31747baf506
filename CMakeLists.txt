cmake_minimum_required(VERSION 3.21)

# The version lives in include/kiip/version.hpp so headers and package agree.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/include/kiip/version.hpp" kiip_version_header)
foreach(part MAJOR MINOR PATCH)
  string(REGEX MATCH "#define KIIP_VERSION_${part} ([0-9]+)" _ "${kiip_version_header}")
  set(KIIP_VERSION_${part} "${CMAKE_MATCH_1}")
endforeach()

project(kiip
  VERSION ${KIIP_VERSION_MAJOR}.${KIIP_VERSION_MINOR}.${KIIP_VERSION_PATCH}
  DESCRIPTION "Header-only real-time optical motion-capture solver and retargeter"
  LANGUAGES CXX)

string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" KIIP_TOP_LEVEL)

option(KIIP_BUILD_TESTS "Build Kiip's tests" ${KIIP_TOP_LEVEL})
option(KIIP_BUILD_EXAMPLES "Build Kiip's examples and the kiip tool" ${KIIP_TOP_LEVEL})
option(KIIP_BUILD_BENCH "Build Kiip's benchmarks" ${KIIP_TOP_LEVEL})
option(KIIP_INSTALL "Generate Kiip's install rules" ${KIIP_TOP_LEVEL})
option(KIIP_NO_EXCEPTIONS "Build Kiip users without exceptions (KIIP_USE_EXCEPTIONS=0)" OFF)
option(KIIP_WARNINGS_AS_ERRORS "Treat warnings as errors in Kiip's own targets" OFF)
option(KIIP_HEADER_TESTS "Compile every public header on its own" OFF)
set(KIIP_SANITIZE "" CACHE STRING "Sanitizers for Kiip's own targets, e.g. address,undefined or thread")
set(KIIP_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of real capture files (shared/data); tests that need it are skipped when absent")

# A parent project that brings its own Eigen (add_subdirectory of Eigen's tree, or an
# imported target) keeps it: Kiip looks for an installed one only when there is none.
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
endif()
include(GNUInstallDirs)  # before the target: its install interface names CMAKE_INSTALL_INCLUDEDIR

add_library(kiip INTERFACE)
add_library(kiip::kiip ALIAS kiip)
target_include_directories(kiip INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(kiip INTERFACE cxx_std_20)
target_link_libraries(kiip INTERFACE Eigen3::Eigen)
if(KIIP_NO_EXCEPTIONS)
  target_compile_definitions(kiip INTERFACE KIIP_USE_EXCEPTIONS=0)
endif()

# Flags for Kiip's own executables (tests, examples, benchmarks); never for consumers.
add_library(kiip_project_options INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(kiip_project_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
    -Wconversion -Wno-sign-conversion)
  if(KIIP_WARNINGS_AS_ERRORS)
    target_compile_options(kiip_project_options INTERFACE -Werror)
  endif()
  if(KIIP_SANITIZE)
    target_compile_options(kiip_project_options INTERFACE -fsanitize=${KIIP_SANITIZE}
      -fno-omit-frame-pointer -fno-sanitize-recover=all)
    target_link_options(kiip_project_options INTERFACE -fsanitize=${KIIP_SANITIZE})
  endif()
endif()

if(KIIP_INSTALL)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY include/kiip TYPE INCLUDE)
  install(TARGETS kiip EXPORT kiipTargets)
  set(kiip_cmake_dir "${CMAKE_INSTALL_DATADIR}/cmake/kiip")
  install(EXPORT kiipTargets NAMESPACE kiip:: DESTINATION "${kiip_cmake_dir}")
  file(CONFIGURE OUTPUT "${PROJECT_BINARY_DIR}/kiipConfig.cmake" CONTENT [[
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
include("${CMAKE_CURRENT_LIST_DIR}/kiipTargets.cmake")
]] @ONLY)
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/kiipConfigVersion.cmake"
    COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
  install(FILES "${PROJECT_BINARY_DIR}/kiipConfig.cmake"
    "${PROJECT_BINARY_DIR}/kiipConfigVersion.cmake" DESTINATION "${kiip_cmake_dir}")
endif()

if(KIIP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KIIP_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(KIIP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
