# The stage order of include/kiip (check_stage_order.py): a header includes only its own
# stage or earlier ones. The second test proves the check fails, naming file and line, on a
# tree that breaks the order.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME kiip_stage_order
    COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/check_stage_order.py"
            "${PROJECT_SOURCE_DIR}/include/kiip")
  add_test(NAME kiip_stage_order_catches_violation
    COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/check_stage_order.py"
            "${CMAKE_CURRENT_SOURCE_DIR}/fixture/kiip")
  set_tests_properties(kiip_stage_order_catches_violation PROPERTIES PASS_REGULAR_EXPRESSION
    "kiip/calibration/calibrate.hpp:4: stage 'calibration' includes kiip/solve/solver.hpp of the later stage 'solve'")
else()
  message(WARNING "kiip: python3 not found; the stage-order check (kiip_stage_order) is disabled")
  add_test(NAME kiip_stage_order COMMAND "${CMAKE_COMMAND}" -E false)
  set_tests_properties(kiip_stage_order PROPERTIES DISABLED TRUE)
endif()
