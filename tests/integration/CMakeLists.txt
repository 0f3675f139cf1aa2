# Integration tests: modules together, end to end.
# The face capturer on a real channel: tracker + publisher -> nats-server -> a subscriber that
# decodes every FaceFrame and rebuilds the face with Algorithm 2 (net; needs the shared video).
avateer_test(track_channel LABELS net SOURCES track_channel_test.cpp
  LIBS avateer::tracker avateer::net avateer::blendshapes avateer::data_schema opencv_imgcodecs)
if(TARGET test_track_channel)
  target_compile_definitions(test_track_channel PRIVATE AVATEER_NATS_SERVER="${NATS_SERVER}")
  target_include_directories(test_track_channel PRIVATE ${CMAKE_SOURCE_DIR}/tests/net)
endif()
