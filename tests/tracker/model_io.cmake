# The ASM model file (asm_core/model_io.h): validate, encode / decode, files; and the "asm_model"
# fuzzer, whose seed corpus fuzz/corpus/asm_model/ the SeedCorpus test writes
# (AVATEER_WRITE_SEED_CORPUS=1 build/tests/test_asm_model_io --gtest_filter='*SeedCorpus*').
avateer_test(asm_model_io LABELS unit
  SOURCES model_io_test.cpp model_io_validate_test.cpp
  LIBS avateer::asm_core)
avateer_fuzzer(asm_model SOURCES fuzz_asm_model.cpp LIBS avateer::asm_core)
