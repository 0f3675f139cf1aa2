# The ASM trainer: shape model, profiles, flips, train() (trainer/train.h and friends).
avateer_test(trainer_train LABELS unit
  SOURCES train_flip_test.cpp train_shape_model_test.cpp train_synthetic_test.cpp train_cascade_test.cpp search_extent_test.cpp
  LIBS avateer::trainer opencv_imgproc)
avateer_test(trainer_train_data LABELS data
  SOURCES train_faces68_data_test.cpp
  LIBS avateer::trainer opencv_imgcodecs)
# The 7-fold cross-validation on faces68: seven trainings and dlib's detector, too slow under ASan.
avateer_test(trainer_train_cv_data LABELS data NO_SANITIZE
  SOURCES train_faces68_cv_data_test.cpp
  LIBS avateer::trainer opencv_imgcodecs)
# The regression cascade trained on 120 real faces and searched on faces68 beside the profile
# search (data). Not in the sanitizer build: training there takes minutes, and the same code runs
# under the sanitizers in trainer_train's unit tests.
avateer_test(trainer_cascade_data LABELS data NO_SANITIZE
  SOURCES train_cascade_data_test.cpp
  LIBS avateer::trainer opencv_imgcodecs)
