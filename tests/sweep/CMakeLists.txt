# pfwheel sweep end to end (pytest with Debian's python3-h5py); the Slurm
# case runs where a cluster is up (.ci/run starts one on localhost).
add_test(NAME cli.sweep
         COMMAND ${PFW_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.py)
set_tests_properties(cli.sweep PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>" LABELS "cli;sweep" TIMEOUT 900)
# Spin runs, their charge measures and the critical speed of a tiny sweep.
add_test(NAME cli.critical_speed
         COMMAND ${PFW_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_critical_speed.py)
set_tests_properties(cli.critical_speed PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>" LABELS "cli;sweep;wheel" TIMEOUT 900)
# The annular drum: periodic boundaries, the inner rim, the charge measures on a scene run.
add_test(NAME cli.drum_annulus
         COMMAND ${PFW_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_drum_annulus.py)
set_tests_properties(cli.drum_annulus PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>" LABELS "cli;sweep" TIMEOUT 900)
# The charge report's angle of repose against exact geometry.
add_executable(pfw_charge_report_tests test_charge_report.cpp)
target_link_libraries(pfw_charge_report_tests PRIVATE pfw_run pfw_flags GTest::gtest_main)
gtest_discover_tests(pfw_charge_report_tests PROPERTIES LABELS "sweep;physics" DISCOVERY_TIMEOUT 60)
