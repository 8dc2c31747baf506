# The kiip command-line tool: info, synth, solve (and demo, in demo.cpp). It lands in
# <build>/bin/kiip. Topology: FullBody. The target is kiip_tool because `kiip` is the
# header-only library's target; the executable is still called kiip.
add_executable(kiip_tool main.cpp cli.cpp info.cpp synth.cpp solve.cpp demo.cpp character.cpp)
target_link_libraries(kiip_tool PRIVATE kiip::kiip kiip_project_options)
set_target_properties(kiip_tool PROPERTIES OUTPUT_NAME kiip
  RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")

if(KIIP_BUILD_TESTS)
  # tests/unit/cli runs this executable: tell it where it is, and build it first.
  if(TARGET kiip_test_cli)
    target_compile_definitions(kiip_test_cli PRIVATE KIIP_CLI_PATH="$<TARGET_FILE:kiip_tool>")
    add_dependencies(kiip_test_cli kiip_tool)
  endif()

  add_test(NAME kiip_cli_help COMMAND kiip_tool --help)
  # No command is bad usage: exactly exit code 2 (a crash must not pass).
  add_test(NAME kiip_cli_no_command
    COMMAND sh -c "\"$0\"; test $? -eq 2" $<TARGET_FILE:kiip_tool>)

  # A solved BVH loaded by three.js's BVHLoader under node must put every joint where the
  # joints CSV says (skipped, 77, without node or tests/js/node_modules/three).
  add_test(NAME kiip_cli_bvh_threejs
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/tests/bvh_threejs.sh" $<TARGET_FILE:kiip_tool>
            "${PROJECT_SOURCE_DIR}/tests/js" "${CMAKE_CURRENT_BINARY_DIR}/threejs")
  set_tests_properties(kiip_cli_bvh_threejs PROPERTIES SKIP_RETURN_CODE 77)
endif()
