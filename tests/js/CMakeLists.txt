# three.js cross-check of the BVH writer: BVH files written by Kiip must load in three.js's
# BVHLoader with the bone world positions Kiip's forward kinematics gives. Needs node and
# `npm ci --prefix tests/js`; the tests report themselves skipped (77) otherwise.
add_executable(kiip_bvh_js_fixture bvh_js_fixture.cpp)
target_link_libraries(kiip_bvh_js_fixture PRIVATE kiip::kiip kiip_project_options)

add_test(NAME kiip_test_bvh_threejs
  COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/run_bvh_check.sh" $<TARGET_FILE:kiip_bvh_js_fixture>
          "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/synthetic" 1e-3)
set_tests_properties(kiip_test_bvh_threejs PROPERTIES SKIP_RETURN_CODE 77)

# The real BVH files, re-encoded by Kiip (skipped when KIIP_DATA_DIR lacks them).
add_test(NAME kiip_test_data_bvh_threejs
  COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/run_bvh_check.sh" $<TARGET_FILE:kiip_bvh_js_fixture>
          "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/data" 1e-3
          "${KIIP_DATA_DIR}/bvh/bvh11/131_01.bvh"
          "${KIIP_DATA_DIR}/bvh/bvh11/scaled_131_01.bvh"
          "${KIIP_DATA_DIR}/bvh/pymo/AV_8Walk_Meredith_HVHA_Rep1.bvh")
set_tests_properties(kiip_test_data_bvh_threejs PROPERTIES SKIP_RETURN_CODE 77)

# A character retargeted from the synthetic actor (other proportions, fingers, roll joints,
# random rest rotations, z-up at rest), in millimetres: three.js must put every joint where
# Kiip's retargeter does (CharacterPose world positions) within 0.1 mm.
add_test(NAME kiip_test_retarget_bvh_threejs
  COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/run_bvh_check.sh" $<TARGET_FILE:kiip_bvh_js_fixture>
          "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/retarget" 0.1 --retarget)
set_tests_properties(kiip_test_retarget_bvh_threejs PROPERTIES SKIP_RETURN_CODE 77)
