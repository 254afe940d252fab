find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(vcpflight_tests
  test_analysis.cpp
  test_controller.cpp
  test_dynamics.cpp
  test_riccati.cpp
  test_robustness.cpp
  test_so3.cpp
  test_validation.cpp
  test_vcp_coordinates.cpp
)
target_link_libraries(vcpflight_tests PRIVATE vcpflight::vcpflight GTest::gtest_main)
vcpflight_project_target(vcpflight_tests)
gtest_discover_tests(vcpflight_tests DISCOVERY_TIMEOUT 120)

if(NOT VCPFLIGHT_SANITIZERS)
  add_test(NAME installed_package_example
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${PROJECT_BINARY_DIR}/installed-example -DGENERATOR=${CMAKE_GENERATOR}
                   -P ${PROJECT_SOURCE_DIR}/cmake/test_installed_package.cmake)
endif()
