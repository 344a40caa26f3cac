find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(retime_tests
  test_rotation.cpp
  test_evaluate.cpp
  test_resample.cpp
)
target_link_libraries(retime_tests PRIVATE retime GTest::gtest_main)
gtest_discover_tests(retime_tests DISCOVERY_TIMEOUT 60)
