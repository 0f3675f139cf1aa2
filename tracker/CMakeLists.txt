# tracker: the ASM core library (asm-core/, its own target) and the tracker proper: capture
# sources, landmark sources (dlib is included by src/landmark_source_dlib.cpp only), tracking and
# filtering, the track program's pieces.
add_subdirectory(asm-core)
find_package(dlib REQUIRED)

avateer_module(tracker
  SOURCES src/video_source.cpp src/landmark_source_asm.cpp src/landmark_source_dlib.cpp src/head_pose.cpp src/frame_source.cpp src/frame_source_camera.cpp src/frame_source_files.cpp
    src/landmark_filter.cpp src/sparse_to_dense.cpp src/face_tracker.cpp src/face_publisher.cpp src/track_metrics.cpp src/appearance_check.cpp
    src/model_path.cpp src/landmark_source_pts.cpp src/landmark_source_open.cpp
  PUBLIC_DEPS avateer::asm_core avateer::data_schema avateer::blendshapes avateer::net opencv_core
  PRIVATE_DEPS opencv_videoio opencv_imgproc opencv_calib3d dlib::dlib opencv_imgcodecs)
avateer_unsanitized_sources(src/landmark_source_dlib.cpp)  # dlib's shape predictor (cmake/avateer.cmake)
