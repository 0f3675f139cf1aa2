# Integration tests: modules together, end to end.
# The face capturer on a real channel: tracker + publisher -> nats-server -> a subscriber that
# decodes every FaceFrame and rebuilds the face with Algorithm 2 (net; needs the shared video).
avateer_test(track_channel LABELS net SOURCES track_channel_test.cpp
  LIBS avateer::tracker avateer::net avateer::blendshapes avateer::data_schema opencv_imgcodecs)
if(TARGET test_track_channel)
  target_compile_definitions(test_track_channel PRIVATE AVATEER_NATS_SERVER="${NATS_SERVER}")
  target_include_directories(test_track_channel PRIVATE ${CMAKE_SOURCE_DIR}/tests/net)
endif()
# A recorded face channel from the tracker renders on an avatar: avateer-track --record, then
# avateer-view offline with and without --face-recording on CesiumMan and RobotExpressive (gl, data).
avateer_test(face_on_avatar LABELS gl data SOURCES face_on_avatar_test.cpp
  LIBS avateer_test_run_program avateer::render avateer::data_schema opencv_core opencv_imgcodecs opencv_imgproc)
if(TARGET test_face_on_avatar)
  target_compile_definitions(test_face_on_avatar PRIVATE AVATEER_TRACK_BIN="$<TARGET_FILE:avateer-track>"
    AVATEER_VIEW_BIN="$<TARGET_FILE:avateer-view>")
  add_dependencies(test_face_on_avatar avateer-track avateer-view)
endif()
# The body loop on a private nats-server: avateer-view live offscreen, then avateer-body
# --synthetic (and --bvh with the shared data) into its room; the avatar is drawn and moves (net, gl).
avateer_test(body_view_loop LABELS net gl SOURCES body_view_loop_test.cpp
  LIBS avateer_test_run_program avateer::net avateer::render opencv_core opencv_imgcodecs opencv_imgproc)
if(TARGET test_body_view_loop)
  target_compile_definitions(test_body_view_loop PRIVATE AVATEER_BODY_BIN="$<TARGET_FILE:avateer-body>"
    AVATEER_VIEW_BIN="$<TARGET_FILE:avateer-view>" AVATEER_NATS_SERVER="${NATS_SERVER}")
  target_include_directories(test_body_view_loop PRIVATE ${CMAKE_SOURCE_DIR}/tests/net)
  add_dependencies(test_body_view_loop avateer-body avateer-view)
endif()
