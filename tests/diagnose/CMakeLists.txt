# Tests of the diagnosis stage: hidden effects in synthetic records, the catalogue.
add_executable(pfw_diagnose_tool diagnose_tool.cpp)
target_include_directories(pfw_diagnose_tool PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pfw_diagnose_tool PRIVATE pfw_diagnose)

# Hidden-effect tests (default suite: 6 draws per effect; run time in docs/diagnosis.md).
add_executable(pfw_diagnose_tests test_diagnose.cpp)
target_include_directories(pfw_diagnose_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../ident)
target_link_libraries(pfw_diagnose_tests PRIVATE pfw_diagnose GTest::gtest_main)
gtest_discover_tests(pfw_diagnose_tests PROPERTIES LABELS diagnose DISCOVERY_TIMEOUT 60)

# `pfwheel diagnose` and `identify --model` on the command line: JSON keys, pooling, refusals.
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${_gen})
add_test(NAME diagnose_cli_json
         COMMAND ${PFW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.py $<TARGET_FILE:pfwheel>
                 $<TARGET_FILE:pfw_diagnose_tool> ${_gen})
set_tests_properties(diagnose_cli_json PROPERTIES LABELS diagnose)

# The rates claimed in docs/diagnosis.md: 100 draws per effect and 300 clean
# records (seeds 1000-); run time in docs/diagnosis.md.
add_test(NAME diagnose_hidden_effect_sweep COMMAND pfw_diagnose_tool sweep 100 1000)
set_tests_properties(diagnose_hidden_effect_sweep PROPERTIES LABELS "diagnose;long" TIMEOUT 3600)
