add_executable(pfw_wheel_tests test_carcass_mesh.cpp test_carcass_sizing.cpp test_chainmail.cpp test_spin_up.cpp test_escape.cpp test_saved_state.cpp test_link_law.cpp)
target_link_libraries(pfw_wheel_tests PRIVATE pfw_wheel pfw_io pfw_flags GTest::gtest_main)
target_compile_definitions(pfw_wheel_tests PRIVATE PFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(pfw_wheel_tests PROPERTIES LABELS "wheel;physics" DISCOVERY_TIMEOUT 60)
# The same drop at two steps, ensembles of 5 (issue 12 part 1; about 12 minutes): label long.
add_test(NAME wheel.link_law_two_steps
         COMMAND ${PFW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/link_law_two_steps.py $<TARGET_FILE:pfwheel>)
set_tests_properties(wheel.link_law_two_steps PROPERTIES LABELS "long;wheel;physics" TIMEOUT 1800)
# The carcass's sag at rest at two sphere moduli, against the fill seeds' spread (about 3 minutes on 2 cores).
add_test(NAME wheel.sag_two_moduli
         COMMAND ${PFW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sag_two_moduli.py $<TARGET_FILE:pfwheel>)
set_tests_properties(wheel.sag_two_moduli PROPERTIES LABELS "long;wheel;physics" TIMEOUT 1800)
# Effects hidden in simulated "measured" data, traced back by pfwheel extend (issue 12 part 5; about 10 minutes on 2 cores).
add_test(NAME wheel.hidden_effect
         COMMAND ${PFW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hidden_effect.py $<TARGET_FILE:pfwheel>)
set_tests_properties(wheel.hidden_effect PROPERTIES LABELS "long;wheel;physics" TIMEOUT 3600)
