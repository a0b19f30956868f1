add_executable(pfw_core_tests
  test_contact_physics.cpp
  test_energy.cpp
  test_walls.cpp
  test_determinism.cpp
  test_deformable_wall.cpp
  test_neighbour.cpp
  test_block_balancer.cpp
  test_pair_pass.cpp
  test_wall_pass.cpp
  test_guard.cpp
  test_periodic_drum.cpp)
target_include_directories(pfw_core_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(pfw_core_tests PRIVATE pfw_core pfw_flags GTest::gtest_main)
gtest_discover_tests(pfw_core_tests PROPERTIES LABELS "core;physics" DISCOVERY_TIMEOUT 60)
# The contact-law loops of the pair and wall passes stay vectorised: check_vectorised.sh reads
# the object code (optimised GCC builds on x86-64, where the loop is compiled
# for SSE2 and AVX2).
find_program(PFW_OBJDUMP objdump)
# (Not under a sanitizer: its instrumentation changes the object code.)
if(PFW_OBJDUMP AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
   AND CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$" AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  add_test(NAME PairPass.LoopIsVectorised
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_vectorised.sh "$<TARGET_OBJECTS:pfw_core>")
  set_tests_properties(PairPass.LoopIsVectorised PROPERTIES LABELS "core;build")
endif()
