# crops.csv source photos and the one fold assignment of a dataset (trainer/folds.h), and the
# crops.csv parser on untrusted bytes (corpus fuzz/corpus/crops_csv/).
avateer_test(trainer_folds_crops LABELS unit SOURCES folds_crops_test.cpp LIBS avateer::trainer)
avateer_fuzzer(crops_csv SOURCES fuzz_crops_csv.cpp LIBS avateer::trainer)
