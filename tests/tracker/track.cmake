# The tracker proper: filter and metrics (unit), tracking on the real video (data).
avateer_test(tracker_filter LABELS unit SOURCES one_euro_test.cpp model_path_test.cpp LIBS avateer::tracker avateer::blendshapes)
avateer_test(tracker_track_data LABELS data SOURCES face_tracker_data_test.cpp LIBS avateer::tracker avateer::trainer avateer::blendshapes opencv_imgcodecs)
# A dense model trained on faces68 tracking the video: too slow under ASan (training with dlib's boxes).
avateer_test(tracker_track_dense_data LABELS data NO_SANITIZE SOURCES face_tracker_dense_data_test.cpp
  LIBS avateer::tracker avateer::trainer avateer::blendshapes opencv_imgcodecs)
