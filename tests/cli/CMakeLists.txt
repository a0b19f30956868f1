# End-to-end checks of the pfwheel binary (pytest with Debian's python3-h5py).
add_test(NAME cli.run_and_bench
         COMMAND ${PFW_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_run_cli.py)
set_tests_properties(cli.run_and_bench PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>" LABELS "cli" TIMEOUT 300)
