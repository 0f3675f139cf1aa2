# Frame sources for the live tracker (tracker/frame_source.h): cameras, videos, image folders, replays.
avateer_test(tracker_frame_source LABELS unit
  SOURCES frame_source_test.cpp
  LIBS avateer::tracker avateer::data_schema opencv_imgcodecs)
avateer_test(tracker_frame_source_data LABELS data
  SOURCES frame_source_data_test.cpp
  LIBS avateer::tracker)
