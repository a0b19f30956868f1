add_executable(pfw_wheel_tests test_carcass_mesh.cpp test_chainmail.cpp)
target_link_libraries(pfw_wheel_tests PRIVATE pfw_wheel pfw_flags GTest::gtest_main)
gtest_discover_tests(pfw_wheel_tests PROPERTIES LABELS "wheel;physics" DISCOVERY_TIMEOUT 60)
