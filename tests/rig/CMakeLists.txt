# Tests of the Bullet rig: arm, hub motor, pin, accelerometer.
add_executable(pfw_rig_tests test_rig.cpp)
target_link_libraries(pfw_rig_tests PRIVATE pfw_rig pfw_flags GTest::gtest_main)
gtest_discover_tests(pfw_rig_tests TEST_PREFIX "rig." PROPERTIES LABELS "rig;physics" DISCOVERY_TIMEOUT 60)
