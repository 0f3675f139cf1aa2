# crops.csv source photos and the one fold assignment of a dataset (trainer/folds.h), and the
# crops.csv parser on untrusted bytes (corpus fuzz/corpus/crops_csv/).
avateer_test(trainer_folds_crops LABELS unit SOURCES folds_crops_test.cpp LIBS avateer::trainer)
avateer_fuzzer(crops_csv SOURCES fuzz_crops_csv.cpp LIBS avateer::trainer)
# The per-face evaluation file read back (trainer/fold_report.h), and its parser on untrusted bytes.
avateer_test(trainer_fold_report LABELS unit SOURCES fold_report_test.cpp LIBS avateer::trainer)
avateer_fuzzer(eval_faces SOURCES fuzz_eval_faces.cpp LIBS avateer::trainer)
