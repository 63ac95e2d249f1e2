# ctest driver of one FRI fuzz target: fresh corpus from the seeds, a bounded run, failure on any
# crash, sanitizer report or missing fuzzer (never a silent skip).
#   cmake -DFUZZER=... -DCORPUS_TOOL=... -DWORK=... -DKIND=monitoring|command -DSECONDS=15
#         [-DMISSING=reason] -P run_fuzz.cmake
if(MISSING)
  message(FATAL_ERROR "FRI fuzz target cannot run: ${MISSING}")
endif()
foreach(f FUZZER CORPUS_TOOL)
  if(NOT EXISTS "${${f}}")
    message(FATAL_ERROR "FRI fuzz target cannot run: ${${f}} was not built")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/corpus" "${WORK}/seeds/monitoring" "${WORK}/seeds/command" "${WORK}/artifacts")
execute_process(COMMAND "${CORPUS_TOOL}" "${WORK}/seeds/monitoring" "${WORK}/seeds/command"
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "writing the seed corpus failed (${rc})")
endif()
# New inputs go to the first directory; the seeds stay as written.
execute_process(
  COMMAND "${FUZZER}" -max_total_time=${SECONDS} -timeout=10 -rss_limit_mb=2048 -max_len=1600
          -print_final_stats=1 "-artifact_prefix=${WORK}/artifacts/" "${WORK}/corpus"
          "${WORK}/seeds/${KIND}"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(WRITE "${WORK}/fuzz.log" "${out}${err}")
string(REGEX MATCH "stat::number_of_executed_units: *[0-9]+" runs "${err}")
if(NOT rc EQUAL 0 OR err MATCHES "ERROR: (Address|UndefinedBehavior)Sanitizer|runtime error:|deadly signal")
  message(FATAL_ERROR "fuzzer ${FUZZER} failed (exit ${rc}); log ${WORK}/fuzz.log, artifacts in ${WORK}/artifacts\n${err}")
endif()
message(STATUS "fuzzer ${KIND}: no crash, no sanitizer report in ${SECONDS} s (${runs})")
