# training_data.h: loading faces from folders, dlib XML and dataset manifests.
avateer_test(trainer_training_data LABELS unit
  SOURCES training_data_test.cpp
  LIBS avateer::trainer avateer::blendshapes opencv_imgcodecs)
avateer_test(trainer_training_data_data LABELS data
  SOURCES training_data_data_test.cpp
  LIBS avateer::trainer avateer::blendshapes)
