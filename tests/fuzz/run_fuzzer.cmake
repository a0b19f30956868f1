# Runs one libFuzzer harness over a scratch copy of its seed corpus (the ctest
# tests fuzz.<name>, tests/fuzz/CMakeLists.txt). Fails when the fuzzer reports
# anything (crash, sanitizer error, leak, timeout, out of memory); the input
# is then under WORK/artifacts/.
#   cmake -DFUZZER=exe -DCORPUS=dir -DWORK=dir -DSECONDS=60 -DRSS_LIMIT_MB=2048
#         -DTIMEOUT=30 [-DDICT=file] -P run_fuzzer.cmake
foreach(v FUZZER CORPUS WORK SECONDS RSS_LIMIT_MB TIMEOUT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_fuzzer.cmake: -D${v}= missing")
  endif()
endforeach()
get_filename_component(FUZZER ${FUZZER} ABSOLUTE)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/corpus ${WORK}/artifacts)
file(GLOB seeds ${CORPUS}/*)
if(seeds)
  file(COPY ${seeds} DESTINATION ${WORK}/corpus)
endif()
set(args -max_total_time=${SECONDS} -rss_limit_mb=${RSS_LIMIT_MB} -timeout=${TIMEOUT}
         -print_final_stats=1 -artifact_prefix=${WORK}/artifacts/)
if(DICT)
  list(APPEND args -dict=${DICT})
endif()
string(REPLACE ";" " " shown "${args}")
message(STATUS "${FUZZER} ${shown} ${WORK}/corpus")
execute_process(COMMAND ${FUZZER} ${args} ${WORK}/corpus
                WORKING_DIRECTORY ${WORK} RESULT_VARIABLE rc)
file(GLOB found ${WORK}/artifacts/*)
if(NOT rc EQUAL 0 OR found)
  message(FATAL_ERROR "fuzzer exit status ${rc}; inputs kept: ${found}")
endif()
