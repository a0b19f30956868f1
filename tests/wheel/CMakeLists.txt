add_executable(pfw_wheel_tests test_carcass_mesh.cpp test_chainmail.cpp test_spin_up.cpp test_escape.cpp test_saved_state.cpp)
target_link_libraries(pfw_wheel_tests PRIVATE pfw_wheel pfw_io pfw_flags GTest::gtest_main)
target_compile_definitions(pfw_wheel_tests PRIVATE PFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(pfw_wheel_tests PROPERTIES LABELS "wheel;physics" DISCOVERY_TIMEOUT 60)
