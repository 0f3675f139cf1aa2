# The tracker proper: filter and metrics (unit), tracking on the real video (data).
avateer_test(tracker_filter LABELS unit SOURCES landmark_filter_test.cpp model_path_test.cpp LIBS avateer::tracker avateer::blendshapes)
# open_landmark_source and the ground-truth .pts source (unit; data on faces68/lfpw).
avateer_test(tracker_landmark_sources LABELS unit data SOURCES landmark_source_open_test.cpp LIBS avateer::tracker opencv_imgcodecs opencv_core)
avateer_test(tracker_track_data LABELS data SOURCES face_tracker_data_test.cpp LIBS avateer::tracker avateer::trainer avateer::blendshapes opencv_imgcodecs)
# A dense model trained on faces68 tracking the video: too slow under ASan (training with dlib's boxes).
avateer_test(tracker_track_dense_data LABELS data NO_SANITIZE SOURCES face_tracker_dense_data_test.cpp
  LIBS avateer::tracker avateer::trainer avateer::blendshapes opencv_imgcodecs)
