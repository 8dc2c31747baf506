# The kiip command-line tool: info, synth, solve, calibrate (and demo, in demo.cpp). It lands in
# <build>/bin/kiip. Topology: FullBody. The target is kiip_tool because `kiip` is the
# header-only library's target; the executable is still called kiip.
add_executable(kiip_tool main.cpp cli.cpp info.cpp synth.cpp solve.cpp calibrate.cpp demo.cpp
  character.cpp)
target_link_libraries(kiip_tool PRIVATE kiip::kiip kiip_project_options)
# `kiip solve TAKE... --out-dir` solves takes side by side, a std::thread per core.
find_package(Threads REQUIRED)
target_link_libraries(kiip_tool PRIVATE Threads::Threads)
set_target_properties(kiip_tool PROPERTIES OUTPUT_NAME kiip
  RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")

if(KIIP_BUILD_TESTS)
  # tests/unit/cli runs this executable: tell it where it is, and build it first.
  if(TARGET kiip_test_cli)
    target_compile_definitions(kiip_test_cli PRIVATE KIIP_CLI_PATH="$<TARGET_FILE:kiip_tool>")
    add_dependencies(kiip_test_cli kiip_tool)
  endif()
  # tests/data/real_capture runs it on the real captures too (kiip calibrate, kiip solve).
  if(TARGET kiip_test_data_real_capture)
    target_compile_definitions(kiip_test_data_real_capture PRIVATE KIIP_CLI_PATH="$<TARGET_FILE:kiip_tool>")
    add_dependencies(kiip_test_data_real_capture kiip_tool)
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

# `kiip live` (live*.cpp): Boost.Asio/Beast (header-only, Debian libboost-dev) for sockets,
# HTTP and WebSocket, nlohmann::json (nlohmann-json3-dev) for the clients' JSON. Built only
# when both are found; without them the tool has no live command. The page (web/) and
# three.js, copied from npm's package (tests/live/node_modules/three, or KIIP_THREEJS_DIR),
# land in <build>/share/kiip/web, which kiip live serves; nothing is fetched at run time.
option(KIIP_BUILD_LIVE "Build `kiip live` when Boost.Beast and nlohmann::json are found" ON)
find_package(Boost 1.74 QUIET)
find_package(nlohmann_json 3 QUIET)
find_package(Threads)
if(KIIP_BUILD_LIVE AND Boost_FOUND AND nlohmann_json_FOUND)
  set(KIIP_THREEJS_DIR "${PROJECT_SOURCE_DIR}/tests/live/node_modules/three/build" CACHE PATH
      "three.js's build folder (three.module.js, three.core.js) for kiip live's page")
  set(kiip_live_web "${CMAKE_BINARY_DIR}/share/kiip/web")
  target_sources(kiip_tool PRIVATE live.cpp live_osc.cpp live_server.cpp)
  target_link_libraries(kiip_tool PRIVATE Boost::headers nlohmann_json::nlohmann_json Threads::Threads)
  target_compile_definitions(kiip_tool PRIVATE KIIP_HAVE_LIVE KIIP_LIVE_WEB_DIR="${kiip_live_web}")
  add_custom_target(kiip_live_web
    COMMAND ${CMAKE_COMMAND} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/web -DTHREE=${KIIP_THREEJS_DIR}
            -DDESTINATION=${kiip_live_web} -P ${CMAKE_CURRENT_SOURCE_DIR}/web/copy_web.cmake
    COMMENT "kiip live: the page and three.js into ${kiip_live_web}")
  add_dependencies(kiip_tool kiip_live_web)
  message(STATUS "kiip live: on (page served from ${kiip_live_web})")
  if(KIIP_BUILD_TESTS)
    # Real clients (tests/live: @foxglove/ws-protocol, npm osc, liblo's oscsend/oscdump,
    # headless Chromium through playwright-core); each skips (77) without what it needs. One
    # at a time: they measure rates.
    foreach(case foxglove vmc osc-in stall load browser)
      add_test(NAME kiip_live_${case}
        COMMAND sh "${PROJECT_SOURCE_DIR}/tests/live/live_test.sh" ${case} $<TARGET_FILE:kiip_tool>
                "${PROJECT_SOURCE_DIR}/tests/live" "${CMAKE_CURRENT_BINARY_DIR}/live_${case}" "${KIIP_DATA_DIR}")
      set_tests_properties(kiip_live_${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180
        RESOURCE_LOCK kiip_live LABELS live)
    endforeach()
  endif()
else()
  message(STATUS "kiip live: off (needs Boost >= 1.74 headers and nlohmann_json 3)")
endif()
