# libFuzzer targets for the two FRI 1.15 decoders (issue 5). libFuzzer needs clang while the
# project compiles with g++, so the codec and the generated protobuf code are compiled a second
# time here by clang++ with ASan + UBSan (custom commands, outside the g++ toolchain) and linked
# against Debian's libprotobuf. Each target runs for a bounded time as a ctest (fri_fuzz_*), from
# a fresh copy of a seed corpus of valid messages written by make_fri_corpus (g++). A missing
# clang does not skip the tests: they fail and say why.
find_package(Protobuf REQUIRED)
find_program(SPACEHIL_FUZZ_CXX NAMES clang++-14 clang++ DOC "clang++ with libFuzzer (fuzz targets)")
set(SPACEHIL_FUZZ_SECONDS 15 CACHE STRING "Run time of each FRI fuzz test [s]")

add_executable(make_fri_corpus make_fri_corpus.cpp ${PROJECT_SOURCE_DIR}/tests/support/fri_samples.cpp)
target_include_directories(make_fri_corpus PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(make_fri_corpus PRIVATE spacehil_fri_codec spacehil_warnings)

set(_missing "")
if(NOT SPACEHIL_FUZZ_CXX)
  set(_missing "clang++ not found (scripts/install-deps installs clang and libfuzzer-14-dev)")
else()
  # Can this clang link a libFuzzer binary (libclang-rt / libfuzzer-14-dev present)?
  set(_probe ${CMAKE_CURRENT_BINARY_DIR}/probe)
  file(WRITE ${_probe}.cpp "#include <cstdint>\n#include <cstddef>\nextern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND ${SPACEHIL_FUZZ_CXX} -fsanitize=fuzzer,address,undefined ${_probe}.cpp -o ${_probe}
                  RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_VARIABLE _probe_err)
  if(NOT _rc EQUAL 0)
    set(_missing "${SPACEHIL_FUZZ_CXX} cannot link -fsanitize=fuzzer,address,undefined (libfuzzer-14-dev?): ${_rc} ${_probe_err}")
  endif()
endif()

set(_fuzz_dir ${CMAKE_CURRENT_BINARY_DIR})
if(NOT _missing)
  set(_flags -std=c++20 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined
      -fno-sanitize-recover=all -I${PROJECT_SOURCE_DIR}/src -I${PROJECT_BINARY_DIR}/src)
  set(_pb_cc ${PROJECT_BINARY_DIR}/src/spacehil/fri/fri_1_15.pb.cc)
  set(_codec ${PROJECT_SOURCE_DIR}/src/spacehil/fri/fri_codec.cpp)
  set(_codec_hpp ${PROJECT_SOURCE_DIR}/src/spacehil/fri/fri_codec.hpp)
  add_custom_command(OUTPUT ${_fuzz_dir}/fri_1_15.pb.o
    COMMAND ${SPACEHIL_FUZZ_CXX} ${_flags} -w -c ${_pb_cc} -o ${_fuzz_dir}/fri_1_15.pb.o
    DEPENDS ${_pb_cc} COMMENT "clang++ (ASan/UBSan): fri_1_15.pb.cc" VERBATIM)
  add_custom_command(OUTPUT ${_fuzz_dir}/fri_codec.o
    COMMAND ${SPACEHIL_FUZZ_CXX} ${_flags} -c ${_codec} -o ${_fuzz_dir}/fri_codec.o
    DEPENDS ${_codec} ${_codec_hpp} ${_pb_cc} COMMENT "clang++ (ASan/UBSan): fri_codec.cpp" VERBATIM)
  set(_fuzzers "")
  foreach(kind monitoring command)
    if(kind STREQUAL "command")
      set(_is_command 1)
    else()
      set(_is_command 0)
    endif()
    add_custom_command(OUTPUT ${_fuzz_dir}/fri_fuzz_${kind}
      COMMAND ${SPACEHIL_FUZZ_CXX} ${_flags} -DSPACEHIL_FUZZ_COMMAND=${_is_command}
              -c ${CMAKE_CURRENT_SOURCE_DIR}/fri_decode_fuzz.cpp -o ${_fuzz_dir}/fri_decode_fuzz_${kind}.o
      COMMAND ${SPACEHIL_FUZZ_CXX} -fsanitize=fuzzer,address,undefined ${_fuzz_dir}/fri_decode_fuzz_${kind}.o
              ${_fuzz_dir}/fri_codec.o ${_fuzz_dir}/fri_1_15.pb.o ${Protobuf_LIBRARIES} -lpthread
              -o ${_fuzz_dir}/fri_fuzz_${kind}
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fri_decode_fuzz.cpp ${_codec_hpp} ${_fuzz_dir}/fri_codec.o
              ${_fuzz_dir}/fri_1_15.pb.o
      COMMENT "clang++ libFuzzer target fri_fuzz_${kind}" VERBATIM)
    list(APPEND _fuzzers ${_fuzz_dir}/fri_fuzz_${kind})
  endforeach()
  add_custom_target(fri_fuzzers ALL DEPENDS ${_fuzzers})
  add_dependencies(fri_fuzzers spacehil_fri_codec)  # the generated .pb.cc/.pb.h
else()
  message(WARNING "FRI fuzz targets not built: ${_missing}; the fri_fuzz_* tests will fail")
endif()

foreach(kind monitoring command)
  add_test(NAME fri_fuzz_${kind}
    COMMAND ${CMAKE_COMMAND} -DFUZZER=${_fuzz_dir}/fri_fuzz_${kind}
            -DCORPUS_TOOL=$<TARGET_FILE:make_fri_corpus> -DWORK=${_fuzz_dir}/run_${kind}
            -DKIND=${kind} -DSECONDS=${SPACEHIL_FUZZ_SECONDS} "-DMISSING=${_missing}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.cmake)
  set_tests_properties(fri_fuzz_${kind} PROPERTIES TIMEOUT 180 LABELS fuzz)
endforeach()
