# The drop test's speed against the drum benchmark's, side by side in one
# job (a report that prints the ratio, never a timed pass/fail): label long.
add_test(NAME perf.drop_vs_drum
         COMMAND ${PFW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/drop_vs_drum.py --pfwheel $<TARGET_FILE:pfwheel> --reps 3)
set_tests_properties(perf.drop_vs_drum PROPERTIES LABELS "perf;long" TIMEOUT 1800)
