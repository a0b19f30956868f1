# libFuzzer harnesses for every parser of user input (tests/fuzz/README.md).
# Reached only with PFW_FUZZ=ON (tests/CMakeLists.txt), i.e. the fuzz preset:
#   cmake --preset fuzz && cmake --build --preset fuzz -j1 && ctest --preset fuzz
# The preset compiles everything (the pfw libraries too) with
#   -fsanitize=address,undefined -fsanitize=fuzzer-no-link -fno-sanitize-recover=undefined
# through CMAKE_CXX_FLAGS (no change to src/ or to pfw_flags); the harnesses
# add -fsanitize=fuzzer (libFuzzer's main).
# Without PFW_FUZZ (every other build, CI's included): each harness built
# with replay_main.cpp instead of libFuzzer, and run once over its seed corpus
# and its kept findings (fuzz_replay.NAME, label fuzz_replay; seconds): every
# fault the campaigns found stays fixed. fuzz_record_h5's crash-, leak-, oom-
# and timeout- findings are left out: they are faults of Debian's libhdf5
# 1.10.8 on damaged files (a crash, a hang), not pfwheel's (findings/README.md).
if(NOT PFW_FUZZ)
  function(pfw_fuzz_replay name lib)
    add_executable(${name}_replay ${name}.cpp replay_main.cpp)
    target_link_libraries(${name}_replay PRIVATE ${lib} pfw_common pfw_flags)
    target_include_directories(${name}_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${name}_replay PRIVATE PFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/findings/${name})
      file(GLOB kept LIST_DIRECTORIES false ${CMAKE_CURRENT_SOURCE_DIR}/findings/${name}/*)
      list(FILTER kept EXCLUDE REGEX "\\.txt$")
      if(name STREQUAL "fuzz_record_h5")
        list(FILTER kept EXCLUDE REGEX "/(crash|leak|oom|timeout)-[0-9a-f]+$")
      endif()
      list(APPEND inputs ${kept})
    endif()
    add_test(NAME fuzz_replay.${name} COMMAND ${name}_replay ${inputs})
    set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS "fuzz_replay;reliability" TIMEOUT 300
                         ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
  endfunction()
  pfw_fuzz_replay(fuzz_scene_config pfw_io)
  pfw_fuzz_replay(fuzz_wheel_config pfw_io)
  pfw_fuzz_replay(fuzz_sweep_file pfw_io)
  pfw_fuzz_replay(fuzz_record_csv pfw_ident)
  pfw_fuzz_replay(fuzz_checkpoint pfw_io)
  pfw_fuzz_replay(fuzz_stl pfw_io)
  pfw_fuzz_replay(fuzz_lammps_data pfw_io)
  pfw_fuzz_replay(fuzz_measured_table pfw_compare)
  pfw_fuzz_replay(fuzz_candidates_file pfw_io)
  pfw_fuzz_replay(fuzz_record_h5 pfw_io)
  # The libhdf5 findings left out above, through the command line, which
  # reads an HDF5 record in a child process: each one an error entry, exit 2.
  add_test(NAME fuzz_replay.fuzz_record_h5_guarded
           COMMAND ${PFW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_guarded_record_h5.py $<TARGET_FILE:pfwheel>
                   ${CMAKE_CURRENT_SOURCE_DIR}/findings/fuzz_record_h5)
  set_tests_properties(fuzz_replay.fuzz_record_h5_guarded PROPERTIES LABELS "fuzz_replay;reliability" TIMEOUT 300)
  return()
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PFW_FUZZ needs clang (libFuzzer): configure with the fuzz preset "
                      "(CMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()

set(PFW_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz.<name> test fuzzes its harness for")
set(PFW_FUZZ_RSS_LIMIT_MB 2048 CACHE STRING "libFuzzer -rss_limit_mb of the fuzz tests")

add_custom_target(pfw_fuzzers)

# pfw_fuzzer(NAME LIB [DICT file] [TIMEOUT s] [LABELS extra...])
#   NAME: tests/fuzz/NAME.cpp, corpus tests/fuzz/corpus/NAME/; LIB: what it links.
#   The ctest test fuzz.NAME copies the corpus to a scratch folder (the seeds
#   in the source tree are never touched) and fuzzes for PFW_FUZZ_SECONDS.
function(pfw_fuzzer name lib)
  cmake_parse_arguments(PARSE_ARGV 2 F "" "DICT;TIMEOUT" "LABELS")
  if(NOT F_TIMEOUT)
    set(F_TIMEOUT 30)
  endif()
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${lib} pfw_common)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE PFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  add_dependencies(pfw_fuzzers ${name})
  set(dict_arg "")
  if(F_DICT)
    set(dict_arg "-DDICT=${CMAKE_CURRENT_SOURCE_DIR}/${F_DICT}")
  endif()
  add_test(NAME fuzz.${name}
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${name}>
                   -DCORPUS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/${name}
                   -DSECONDS=${PFW_FUZZ_SECONDS} -DRSS_LIMIT_MB=${PFW_FUZZ_RSS_LIMIT_MB}
                   -DTIMEOUT=${F_TIMEOUT} ${dict_arg}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  math(EXPR ctest_timeout "${PFW_FUZZ_SECONDS} + 300")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS "fuzz;${F_LABELS}" TIMEOUT ${ctest_timeout}
                       ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
endfunction()

pfw_fuzzer(fuzz_scene_config pfw_io DICT yaml.dict)
pfw_fuzzer(fuzz_wheel_config pfw_io DICT yaml.dict)
pfw_fuzzer(fuzz_sweep_file pfw_io DICT yaml.dict TIMEOUT 60)
pfw_fuzzer(fuzz_record_csv pfw_ident)
pfw_fuzzer(fuzz_checkpoint pfw_io)
pfw_fuzzer(fuzz_stl pfw_io)
pfw_fuzzer(fuzz_lammps_data pfw_io)
pfw_fuzzer(fuzz_measured_table pfw_compare)
pfw_fuzzer(fuzz_candidates_file pfw_io DICT yaml.dict)
# Mostly fuzzes Debian's libhdf5 1.10.8, which crashes and leaks on damaged
# files (tests/fuzz/findings/README.md): label hdf5, so that
# `ctest --preset fuzz -LE hdf5` can leave it out.
pfw_fuzzer(fuzz_record_h5 pfw_io LABELS hdf5)
