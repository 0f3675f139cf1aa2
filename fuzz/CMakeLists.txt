# libFuzzer targets: one per parser of untrusted bytes, each with a seed corpus in corpus/<name>/.
# scripts/fuzz SECONDS runs them all; CI runs each for 5 s (tests fuzz.<name>, label fuzz).
# Each target defines avateer::fuzz::run_one (fuzz_target.h); these give it a main.
add_library(avateer_fuzz_replay STATIC replay_main.cpp)
target_link_libraries(avateer_fuzz_replay PUBLIC avateer::data_schema)
add_library(avateer_fuzz_entry STATIC entry.cpp)
target_link_libraries(avateer_fuzz_entry PUBLIC avateer::data_schema)

foreach(target pts dlib_xml annotation template_manifest dataset model_container
               skeleton_frame face_frame texture_frame channel_announce recording)
  avateer_fuzzer(${target} SOURCES data_schema_fuzzers.cpp LIBS avateer::data_schema)
  target_compile_definitions(fuzz_${target} PRIVATE AVATEER_FUZZ_TARGET="${target}")
endforeach()

# Regenerates the seed corpus from the test fixtures (run by hand; see the file's header).
if(NOT AVATEER_SANITIZE)
  add_executable(write_seed_corpus write_seed_corpus.cpp)
  target_link_libraries(write_seed_corpus PRIVATE avateer::data_schema)
  set_target_properties(write_seed_corpus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endif()

# Every corpus folder belongs to a fuzz target, and every entry of corpus/invalid.txt names one
# (the fuzz_replay tests check each target's seeds and entries).
if(NOT AVATEER_SANITIZE)
  get_property(fuzzers GLOBAL PROPERTY AVATEER_FUZZERS)
  string(REPLACE ";" "," fuzzers "${fuzzers}")  # one argument
  add_test(NAME fuzz_corpus.folders_and_invalid_list
    COMMAND ${CMAKE_COMMAND} -DCORPUS=${CMAKE_CURRENT_SOURCE_DIR}/corpus -DFUZZERS=${fuzzers} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_corpus.cmake)
  set_tests_properties(fuzz_corpus.folders_and_invalid_list PROPERTIES LABELS unit)
endif()
