# Helpers shared by every module's CMakeLists.txt. Each module is one library target,
# avateer::<name>, with its public headers under <module>/include/avateer/<name>/.

# avateer_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
function(avateer_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(avateer_${name} STATIC ${M_SOURCES})
  add_library(avateer::${name} ALIAS avateer_${name})
  target_include_directories(avateer_${name}
    PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(avateer_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  set_target_properties(avateer_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(AVATEER_SANITIZE)
    target_compile_options(avateer_${name} PRIVATE -fsanitize=fuzzer-no-link)   # what the fuzzers link
  endif()
endfunction()

# avateer_unsanitized_sources(<file>...): in the sanitizer build these sources compile at -O2 and
# without sanitizer instrumentation. Only for the few files that are almost all a third-party
# library's templates (dlib's HOG detector and shape predictor): instrumented at -O1 they made the
# real-data tests 10-25x slower than in the Release build (asm_detect_data: 108 s against 4 s),
# and what the sanitizers checked there was dlib's code, not ours. Call it in the CMakeLists.txt
# that adds the target.
function(avateer_unsanitized_sources)
  if(AVATEER_SANITIZE)
    set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS "-O2;-fno-sanitize=all")
  endif()
endfunction()

# avateer_program(<name> SOURCES ... LIBS ...): a user-facing program, build/bin/avateer-<name>.
function(avateer_program name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(avateer-${name} ${P_SOURCES})
  target_link_libraries(avateer-${name} PRIVATE ${P_LIBS} CLI11::CLI11)
  target_compile_definitions(avateer-${name} PRIVATE AVATEER_PROGRAM_NAME="avateer-${name}")   # apps/common/cli.h
  add_test(NAME program.${name}.help COMMAND avateer-${name} --help)
  set_tests_properties(program.${name}.help PROPERTIES LABELS "unit" PASS_REGULAR_EXPRESSION "Usage")
endfunction()

# avateer_test(<name> LABELS <l>... SOURCES ... LIBS ... [NO_SANITIZE])
# One GoogleTest executable; every TEST in it is its own CTest test "<name>.<Suite>.<Test>",
# carrying LABELS (unit, data, gl, gui, net, fuzz, slow). In the sanitizer build only tests
# labelled unit or data, and not gl, are registered (named "asan.<name>...."). NO_SANITIZE keeps a
# test out of the sanitizer build: for tests that train models on real data, whose code the unit
# tests already run under the sanitizers, and which would take many minutes there.
function(avateer_test name)
  cmake_parse_arguments(T "NO_SANITIZE" "TIMEOUT" "LABELS;SOURCES;LIBS" ${ARGN})
  if(AVATEER_SANITIZE AND T_NO_SANITIZE)
    return()
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set(prefix "${name}.")
  if(AVATEER_SANITIZE)
    if("gl" IN_LIST T_LABELS OR "gui" IN_LIST T_LABELS)
      return()
    endif()
    if(NOT "unit" IN_LIST T_LABELS AND NOT "data" IN_LIST T_LABELS)
      return()
    endif()
    set(prefix "asan.${name}.")
    list(APPEND T_LABELS asan)
  endif()
  add_executable(test_${name} ${T_SOURCES})
  target_link_libraries(test_${name} PRIVATE ${T_LIBS} avateer_testing GTest::gtest_main)
  set_target_properties(test_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(test_${name}
    TEST_PREFIX "${prefix}"
    NO_PRETTY_TYPES NO_PRETTY_VALUES
    TEST_LIST test_${name}_TESTS
    DISCOVERY_TIMEOUT 120
    PROPERTIES TIMEOUT ${T_TIMEOUT})
  # Labels are set by a script that CTest runs after the discovered tests are defined:
  # gtest_discover_tests (CMake 3.25) splits a list-valued property such as "data;slow" into
  # separate words, so LABELS cannot go through its PROPERTIES.
  set(labels_script ${CMAKE_CURRENT_BINARY_DIR}/test_${name}_labels.cmake)
  file(WRITE ${labels_script}
    "if(DEFINED test_${name}_TESTS)\n"
    "  set_tests_properties(\${test_${name}_TESTS} PROPERTIES LABELS \"${T_LABELS}\")\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_script})
endfunction()

# avateer_fuzzer(<name> SOURCES ... LIBS ...)
# A libFuzzer target for one parser of untrusted bytes; its seed corpus is fuzz/corpus/<name>/.
# Its SOURCES define avateer::fuzz::run_one (fuzz/fuzz_target.h): the reader's verdict on one input.
# - Sanitizer build: a real libFuzzer binary, and the CTest test "fuzz.<name>" runs it for
#   AVATEER_FUZZ_SECONDS (5 s) over a scratch copy of the corpus (label fuzz).
# - Normal build: the same target linked with a replay driver, and "fuzz_replay.<name>" runs
#   every corpus file through it once (label unit), so the corpus is a regression suite too: each
#   seed listed in fuzz/corpus/invalid.txt must be refused, and every other seed must decode.
set(AVATEER_FUZZ_SECONDS 5 CACHE STRING "Seconds each fuzzer runs in the fuzz tests")
# `cmake --build <dir> --target avateer_fuzzers` builds every fuzz target and nothing else.
add_custom_target(avateer_fuzzers)
function(avateer_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  set(corpus ${CMAKE_SOURCE_DIR}/fuzz/corpus/${name})
  if(NOT IS_DIRECTORY ${corpus})
    message(FATAL_ERROR "fuzzer ${name} has no seed corpus at ${corpus}")
  endif()
  add_executable(fuzz_${name} ${F_SOURCES})
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_SOURCE_DIR}/fuzz)
  set_property(GLOBAL APPEND PROPERTY AVATEER_FUZZERS ${name})
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(avateer_fuzzers fuzz_${name})
  if(AVATEER_SANITIZE)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer-no-link)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${name} PRIVATE avateer_fuzz_entry)
    set(work ${CMAKE_BINARY_DIR}/fuzz-work/${name})
    file(MAKE_DIRECTORY ${work})
    add_test(NAME fuzz.${name}
      COMMAND fuzz_${name} -max_total_time=${AVATEER_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
              -print_final_stats=1 ${work} ${corpus})
    set_tests_properties(fuzz.${name} PROPERTIES LABELS "fuzz" TIMEOUT 600)
  else()
    target_link_libraries(fuzz_${name} PRIVATE avateer_fuzz_replay)
    add_test(NAME fuzz_replay.${name} COMMAND fuzz_${name} --expect ${CMAKE_SOURCE_DIR}/fuzz/corpus/invalid.txt ${name} ${corpus})
    set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS "unit")
  endif()
endfunction()
