# From a real C3D to joint centres in C++: read, map a marker set, calibrate from trials,
# solve a take, write joint centres (examples/real_capture/README.md).
add_executable(kiip_real_capture main.cpp)
target_link_libraries(kiip_real_capture PRIVATE kiip::kiip kiip_project_options)
set_target_properties(kiip_real_capture PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
if(KIIP_BUILD_TESTS)
  # On btkdata's functional trials when the data folder is there; skipped (77) otherwise.
  add_test(NAME kiip_example_real_capture
           COMMAND kiip_real_capture "${KIIP_DATA_DIR}/btkdata/others/FunctionalLHip.c3d"
                   "${KIIP_DATA_DIR}/btkdata/others/FunctionalWalk.c3d"
                   "${CMAKE_CURRENT_BINARY_DIR}/real_capture_joints.csv")
  set_tests_properties(kiip_example_real_capture PROPERTIES SKIP_RETURN_CODE 77)
endif()
