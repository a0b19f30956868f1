# Tests of the identification stage.
add_executable(pfw_ident_tests test_certified.cpp test_lm_fit.cpp test_record.cpp test_signal.cpp test_stats.cpp)
target_include_directories(pfw_ident_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pfw_ident_tests PRIVATE pfw_ident GTest::gtest_main)
gtest_discover_tests(pfw_ident_tests PROPERTIES LABELS ident)

# HDF5 group round trip (src/io/record_h5).
add_executable(pfw_ident_h5_tests test_record_h5.cpp)
target_include_directories(pfw_ident_h5_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pfw_ident_h5_tests PRIVATE pfw_io pfw_ident GTest::gtest_main)
gtest_discover_tests(pfw_ident_h5_tests PROPERTIES LABELS ident)

# Helper that writes synthetic records and dumps the PIA's signals.
add_executable(pfw_ident_tool ident_tool.cpp)
target_include_directories(pfw_ident_tool PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pfw_ident_tool PRIVATE pfw_ident)

# `pfwheel identify` on bad records: exit 2, the message, nothing on stdout.
set(_data ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${_gen})
function(pfw_identify_refuses name file regex)
  add_test(NAME ident_cli_${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:pfwheel>;identify;${file}" -DEXPECT_RC=2
                   "-DEXPECT_ERR=${regex}" "-DPRE=${ARGN}" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exit.cmake)
  set_tests_properties(ident_cli_${name} PROPERTIES LABELS ident)
endfunction()
pfw_identify_refuses(nonnumeric ${_data}/bad_nonnumeric.csv "bad_nonnumeric.csv: line 3: value 'abc': not a number")
pfw_identify_refuses(time_not_increasing ${_data}/bad_time_not_increasing.csv "line 6: value '0.002': time_s must increase")
pfw_identify_refuses(uneven ${_data}/bad_uneven.csv "line 5: value '0.007': time_s not evenly sampled")
pfw_identify_refuses(nan ${_data}/bad_nan.csv "line 3: value 'nan': NaN or infinite value")
# An HDF5 record claiming 2^40 samples (found by fuzzing): refused before any allocation.
pfw_identify_refuses(huge_extent ${_data}/bad_huge_extent.h5:/record "more than 100000000 samples: not a drop record")
# A compact dataset that holds no bytes (found by fuzzing): libhdf5 1.10 would
# read it through a null pointer, and h5py crashes on it.
pfw_identify_refuses(compact_no_data ${_data}/bad_compact_no_data.h5:/record
                     "time_s.*value '0 bytes': a compact dataset of 40 values needs 320 bytes: the file is damaged")
# HDF5 records that crash or hang Debian's libhdf5 itself (found by fuzzing:
# tests/fuzz/findings/fuzz_record_h5/README.md): read in a child process, they
# end in exit 2 naming the file and what became of the reader, not in a
# segmentation fault or a hang. The release build's reader is killed by
# SIGSEGV; under AddressSanitizer, ASan's handler reports the fault and the
# reader ends with SIGABRT (abort_on_error, the asan presets) or status 1.
# io.ChildCall.ACrashIsAnOutcome checks the signal's report itself.
pfw_identify_refuses(libhdf5_segv ${_data}/bad_libhdf5_segv.h5:/record
                     "bad_libhdf5_segv.h5: /record: the reader process (was killed by signal [0-9]+ \\(SIG[A-Z]+\\)|ended with status [0-9]+ without an answer) reading this record: libhdf5 cannot read the file")
pfw_identify_refuses(libhdf5_hang "${_data}/bad_libhdf5_hang.h5:/record;--record-timeout-s;2"
                     "bad_libhdf5_hang.h5: /record: the reader process did not finish in 2 s reading this record \\(--record-timeout-s\\)")
add_test(NAME diagnose_cli_libhdf5_segv
         COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:pfwheel>;diagnose;${_data}/bad_libhdf5_segv.h5:/record"
                 -DEXPECT_RC=2 "-DEXPECT_ERR=bad_libhdf5_segv.h5: /record: the reader process"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exit.cmake)
set_tests_properties(diagnose_cli_libhdf5_segv PROPERTIES LABELS ident)
add_test(NAME ident_cli_bad_record_timeout
         COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:pfwheel>;identify;--record-timeout-s;0;${_data}/bad_nan.csv"
                 -DEXPECT_RC=2 "-DEXPECT_ERR=--record-timeout-s: must be a finite number > 0"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exit.cmake)
set_tests_properties(ident_cli_bad_record_timeout PROPERTIES LABELS ident)
pfw_identify_refuses(inf ${_data}/bad_inf.csv "line 4: value '-inf': NaN or infinite value")
pfw_identify_refuses(missing_column ${_data}/bad_missing_column.csv "line 2: .*missing column 'accel_mps2'")
pfw_identify_refuses(cell_count ${_data}/bad_cell_count.csv "line 3: .*expected 2 cells")
pfw_identify_refuses(metadata ${_data}/bad_metadata.csv "line 1: value 'heavy': metadata 'mass_kg' must be a finite number")
pfw_identify_refuses(angle ${_data}/bad_angle.csv "line 3: value '6.3': wheel_angle_rad must lie in")
pfw_identify_refuses(missing_file ${_data}/no_such_file.csv "no_such_file.csv: cannot open the record file")
pfw_identify_refuses(too_short ${_gen}/short.csv "short.csv: line [0-9]+: too few samples for the window"
                     $<TARGET_FILE:pfw_ident_tool> make ${_gen}/short.csv 4 0.1 1 1.0)
pfw_identify_refuses(no_impact ${_gen}/noimpact.csv "noimpact.csv: line [0-9]+: no impact found"
                     $<TARGET_FILE:pfw_ident_tool> make ${_gen}/noimpact.csv 4 0.1 1 3.0 hold-only)
# A bad record among good ones (issue 15): an error entry in the JSON, the
# others identified and pooled, the message on stderr, exit 2
# (check_cli_json.py). A single bad record is refused as above.
add_test(NAME ident_cli_bad_method
         COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:pfwheel>;identify;--method;fft;${_data}/bad_nan.csv"
                 -DEXPECT_RC=2 "-DEXPECT_ERR=method" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exit.cmake)
set_tests_properties(ident_cli_bad_method PROPERTIES LABELS ident)

# A good batch: JSON with records and batch statistics.
add_test(NAME ident_cli_json_batch
         COMMAND ${PFW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_cli_json.py $<TARGET_FILE:pfwheel>
                 $<TARGET_FILE:pfw_ident_tool> ${_gen})
set_tests_properties(ident_cli_json_batch PROPERTIES LABELS ident)

# scipy cross-check (skips with a message where scipy or pytest is missing).
add_test(NAME ident_scipy_crosscheck COMMAND ${PFW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py)
set_tests_properties(ident_scipy_crosscheck PROPERTIES LABELS ident SKIP_RETURN_CODE 77
                     ENVIRONMENT "PFW_IDENT_TOOL=$<TARGET_FILE:pfw_ident_tool>")

# False-fail rate of the certified tolerances over 10 noise seeds (~2 min).
add_executable(pfw_ident_sweep sweep_certified.cpp)
target_include_directories(pfw_ident_sweep PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pfw_ident_sweep PRIVATE pfw_ident)
add_test(NAME ident_certified_seed_sweep COMMAND pfw_ident_sweep 10)
set_tests_properties(ident_certified_seed_sweep PROPERTIES LABELS "ident;long")
