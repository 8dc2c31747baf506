# The README program (tests/package/main.cpp) built with Kiip's source tree added by
# add_subdirectory, as a project that vendors Kiip does. The project brings its own
# Eigen3::Eigen target and forbids find_package(Eigen3), so this also proves that Kiip
# uses a parent's Eigen target instead of looking for an installed Eigen.
cmake_minimum_required(VERSION 3.21)
project(kiip_subdirectory_consumer LANGUAGES CXX)

find_path(KIIP_CONSUMER_EIGEN_DIR Eigen/Core PATH_SUFFIXES eigen3 REQUIRED)
add_library(consumer_eigen INTERFACE)
target_include_directories(consumer_eigen INTERFACE "${KIIP_CONSUMER_EIGEN_DIR}")
add_library(Eigen3::Eigen ALIAS consumer_eigen)
set(CMAKE_DISABLE_FIND_PACKAGE_Eigen3 TRUE)

set(KIIP_SOURCE_TREE "${CMAKE_CURRENT_SOURCE_DIR}/../.." CACHE PATH "Kiip's source tree")
add_subdirectory("${KIIP_SOURCE_TREE}" kiip)
add_executable(kiip_consumer "${CMAKE_CURRENT_SOURCE_DIR}/../package/main.cpp")
target_link_libraries(kiip_consumer PRIVATE kiip::kiip)
