# Kiip's tests. Each folder under unit/ is one Boost.Test executable (kiip_test_<folder>);
# each folder under data/ likewise, but it needs KIIP_DATA_DIR and reports itself skipped
# (exit code 77) when that folder is absent.
find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework)

# The tests compile at -O2, not Release's -O3: a fifth less compile time per unit
# (retarget_test.cpp: 45.6 -> 35.8 s of CPU with g++ 12), and no test is timed. Without
# -ffast-math or FMA (no -march) the two give the same floating-point results, so a test
# that compares with the -O3 kiip tool still compares like with like.
string(REPLACE "-O3" "-O2" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
find_package(Threads REQUIRED)

add_library(kiip_test_support INTERFACE)
target_include_directories(kiip_test_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/support")
target_link_libraries(kiip_test_support INTERFACE kiip::kiip kiip_project_options
  Boost::unit_test_framework Threads::Threads)
target_compile_definitions(kiip_test_support INTERFACE BOOST_TEST_DYN_LINK
  KIIP_DATA_DIR="${KIIP_DATA_DIR}" KIIP_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  KIIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

function(kiip_add_test_folder folder kind)
  get_filename_component(name "${folder}" NAME)
  file(GLOB sources CONFIGURE_DEPENDS "${folder}/*.cpp")
  if(NOT sources)
    return()
  endif()
  set(target "kiip_test_${kind}_${name}")
  if(kind STREQUAL "unit")
    set(target "kiip_test_${name}")
  endif()
  add_executable(${target} ${sources} "${CMAKE_CURRENT_SOURCE_DIR}/support/${kind}_main.cpp")
  target_compile_definitions(${target} PRIVATE KIIP_TEST_MODULE_NAME="${target}")
  target_link_libraries(${target} PRIVATE kiip_test_support)
  add_test(NAME ${target} COMMAND ${target} --log_level=message --report_level=short)
  if(kind STREQUAL "data")
    set_tests_properties(${target} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  set(KIIP_LAST_TEST_TARGET ${target} PARENT_SCOPE)
endfunction()

file(GLOB unit_folders LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/unit/*")
foreach(folder IN LISTS unit_folders)
  if(IS_DIRECTORY "${folder}")
    kiip_add_test_folder("${folder}" unit)
  endif()
endforeach()
# A folder below a unit folder is its own executable too: unit/solve/skeleton_refine is
# kiip_test_skeleton_refine (the refinement's measurement grid is too slow for kiip_test_solve).
kiip_add_test_folder("${CMAKE_CURRENT_SOURCE_DIR}/unit/solve/skeleton_refine" unit)
file(GLOB data_folders LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/data/*")
foreach(folder IN LISTS data_folders)
  if(IS_DIRECTORY "${folder}")
    kiip_add_test_folder("${folder}" data)
  endif()
endforeach()

add_subdirectory(compile_fail)
add_subdirectory(stage_order)
add_subdirectory(no_exceptions)

if(KIIP_HEADER_TESTS)
  # Every public header must compile on its own.
  file(GLOB_RECURSE headers RELATIVE "${PROJECT_SOURCE_DIR}/include" CONFIGURE_DEPENDS
    "${PROJECT_SOURCE_DIR}/include/kiip/*.hpp")
  set(header_sources "")
  foreach(header IN LISTS headers)
    string(MAKE_C_IDENTIFIER "${header}" id)
    set(source "${CMAKE_CURRENT_BINARY_DIR}/headers/${id}.cpp")
    file(CONFIGURE OUTPUT "${source}" CONTENT "#include <${header}>\n#include <${header}>\n")
    list(APPEND header_sources "${source}")
  endforeach()
  # The pipeline with a host's own reader, compiled without the synthetic actor.
  list(APPEND header_sources "${CMAKE_CURRENT_SOURCE_DIR}/headers/pipeline_own_reader.cpp")
  add_library(kiip_header_tests OBJECT ${header_sources})
  target_link_libraries(kiip_header_tests PRIVATE kiip::kiip kiip_project_options)
endif()

add_subdirectory(js)
add_subdirectory(fuzz)
