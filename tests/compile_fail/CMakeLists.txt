# Each .cpp here must fail to compile with the message given on its first line,
# written as `// expect: <regular expression>`. The test builds the target on demand, one
# at a time (a resource lock): two build tools running at once in one Ninja build tree
# would share its .ninja_log and .ninja_deps.
file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(source IN LISTS sources)
  get_filename_component(name "${source}" NAME_WE)
  file(STRINGS "${source}" first_line LIMIT_COUNT 1)
  string(REGEX REPLACE "^// expect: " "" expected "${first_line}")
  set(target "kiip_compile_fail_${name}")
  add_library(${target} OBJECT EXCLUDE_FROM_ALL "${source}")
  target_link_libraries(${target} PRIVATE kiip::kiip)
  add_test(NAME ${target}
    COMMAND ${CMAKE_COMMAND} --build "${CMAKE_BINARY_DIR}" --target ${target})
  set_tests_properties(${target} PROPERTIES PASS_REGULAR_EXPRESSION "${expected}"
    RESOURCE_LOCK kiip_build_tree)
endforeach()
