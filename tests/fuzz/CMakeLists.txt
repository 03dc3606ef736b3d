# Fuzzing, see README.md here.
# Always: the harness entry points (fuzz_<harness>.cpp, one small library each, linking only the
# library under test) and their GoogleTest replay of the seed corpora and the kept crash inputs
# (test_fuzz_replay, label unit). With IBVS_FUZZ=ON (clang; scripts/test configures build-fuzz/
# with -DIBVS_SANITIZE=ON -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link): one libFuzzer binary per
# harness, build-fuzz/fuzz/fuzz_<harness>, linked with -fsanitize=fuzzer,address,undefined.
add_library(ibvs_fuzz_scenario STATIC fuzz_scenario.cpp)
target_link_libraries(ibvs_fuzz_scenario PUBLIC ibvs_sim)
add_library(ibvs_fuzz_empc STATIC fuzz_empc.cpp)
target_link_libraries(ibvs_fuzz_empc PUBLIC ibvs_empc)
add_library(ibvs_fuzz_blob STATIC fuzz_blob.cpp)
target_link_libraries(ibvs_fuzz_blob PUBLIC ibvs_vision)

ibvs_add_test(test_fuzz_replay SOURCES test_fuzz_replay.cpp
              LIBS ibvs_fuzz_scenario ibvs_fuzz_empc ibvs_fuzz_blob LABELS unit)

if(IBVS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IBVS_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
    message(WARNING "IBVS_FUZZ=ON: add -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link so that the "
                    "project libraries get coverage instrumentation")
  endif()
  # harness:entry point (fuzz_entries.hpp):library
  foreach(spec scenario:ScenarioText:scenario overrides:ScenarioOverrides:scenario
               empc:EmpcFile:empc blob:BlobImage:blob)
    string(REPLACE ":" ";" spec "${spec}")
    list(GET spec 0 harness)
    list(GET spec 1 entry)
    list(GET spec 2 lib)
    add_executable(fuzz_${harness} fuzz_main.cpp)
    target_compile_definitions(fuzz_${harness} PRIVATE IBVS_FUZZ_ENTRY=${entry})
    target_link_libraries(fuzz_${harness} PRIVATE ibvs_fuzz_${lib})
    target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer,address,undefined)
    set_target_properties(fuzz_${harness} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                     ${CMAKE_BINARY_DIR}/fuzz)
  endforeach()
endif()
