# End-to-end checks of the pfwheel binary (pytest with Debian's python3-h5py).
add_test(NAME cli.run_and_bench
         COMMAND ${PFW_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_run_cli.py)
set_tests_properties(cli.run_and_bench PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>" LABELS "cli" TIMEOUT 300)
# The small rolling drop test end to end (about a minute on 2 cores).
add_test(NAME cli.drop_small
         COMMAND ${PFW_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_drop_small.py)
set_tests_properties(cli.drop_small PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>" LABELS "cli;wheel" TIMEOUT 600)
# Checkpoints and --resume: stopped, killed and resumed runs against whole ones (about a minute on 2 cores).
add_test(NAME cli.resume
         COMMAND ${PFW_PYTHON} -m pytest -q -s -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_resume.py)
set_tests_properties(cli.resume PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>" LABELS "cli;reliability" TIMEOUT 600)
# pfwheel compare on synthetic records of known models (seconds).
add_test(NAME cli.compare
         COMMAND ${PFW_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_compare.py)
set_tests_properties(cli.compare PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>;PFW_IDENT_TOOL=$<TARGET_FILE:pfw_ident_tool>" LABELS "cli" TIMEOUT 300)
# pfwheel extend on the tiny wheel: the report, resuming, a named cause, bad candidates files (about a minute on 2 cores).
add_test(NAME cli.extend
         COMMAND ${PFW_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_extend.py)
set_tests_properties(cli.extend PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>" LABELS "cli" TIMEOUT 600)
