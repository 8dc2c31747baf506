# kiip_retarget_trace: one foot's contact trace (actor ankle height and speed, the detector's
# contacts, the character's slide with and without foot planting) as the SVG plot of
# docs/retargeting.md (docs/images/foot_contact_trace.svg).
add_executable(kiip_retarget_trace main.cpp)
target_link_libraries(kiip_retarget_trace PRIVATE kiip::kiip kiip_project_options)
set_target_properties(kiip_retarget_trace PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
