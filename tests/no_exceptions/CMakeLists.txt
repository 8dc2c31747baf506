# The set-up errors of setup_errors.hpp, compiled twice: with exceptions under Boost.Test
# (kiip_test_setup_errors) and with -fno-exceptions -fno-rtti and KIIP_USE_EXCEPTIONS=0 in
# a plain main (kiip_test_no_exceptions). Both run in ctest.
add_executable(kiip_test_setup_errors setup_errors_test.cpp
  "${CMAKE_CURRENT_SOURCE_DIR}/../support/unit_main.cpp")
target_compile_definitions(kiip_test_setup_errors PRIVATE
  KIIP_TEST_MODULE_NAME="kiip_test_setup_errors")
target_link_libraries(kiip_test_setup_errors PRIVATE kiip_test_support)
add_test(NAME kiip_test_setup_errors
  COMMAND kiip_test_setup_errors --log_level=message --report_level=short)

add_executable(kiip_test_no_exceptions no_exceptions_main.cpp)
target_compile_options(kiip_test_no_exceptions PRIVATE -fno-exceptions -fno-rtti)
target_compile_definitions(kiip_test_no_exceptions PRIVATE KIIP_USE_EXCEPTIONS=0)
target_link_libraries(kiip_test_no_exceptions PRIVATE kiip::kiip kiip_project_options)
add_test(NAME kiip_test_no_exceptions COMMAND kiip_test_no_exceptions)
