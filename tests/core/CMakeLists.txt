add_executable(pfw_core_tests
  test_contact_physics.cpp
  test_energy.cpp
  test_walls.cpp
  test_determinism.cpp
  test_deformable_wall.cpp
  test_neighbour.cpp
  test_block_balancer.cpp
  test_pair_pass.cpp)
target_include_directories(pfw_core_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(pfw_core_tests PRIVATE pfw_core pfw_flags GTest::gtest_main)
gtest_discover_tests(pfw_core_tests PROPERTIES LABELS "core;physics" DISCOVERY_TIMEOUT 60)
