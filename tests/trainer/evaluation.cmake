# Cross-validation folds and the evaluation measures (trainer/folds.h, trainer/evaluation.h).
avateer_test(trainer_evaluation LABELS unit
  SOURCES folds_test.cpp evaluation_test.cpp
  LIBS avateer::trainer opencv_imgcodecs nlohmann_json::nlohmann_json)
avateer_test(trainer_evaluation_data LABELS data
  SOURCES folds_data_test.cpp
  LIBS avateer::trainer)
