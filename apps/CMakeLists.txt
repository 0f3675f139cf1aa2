# The programs a user runs: build/bin/avateer-<name>. Each answers --help (tested).
# The programs' shared pieces, compiled once (apps/common/): progress bars, the --template argument,
# and the training options of avateer-train and avateer-eval.
add_library(avateer_apps_common STATIC common/progress.cpp common/template_arg.cpp common/training.cpp)
target_link_libraries(avateer_apps_common PUBLIC avateer::trainer avateer::asm_core avateer::blendshapes CLI11::CLI11 PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(avateer_apps_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
avateer_program(schema SOURCES schema/main.cpp LIBS avateer::data_schema)
avateer_program(annotate SOURCES annotate/main.cpp LIBS avateer::annotator avateer::blendshapes avateer_apps_common)
# auto and flip refuse to write into the shared data (read-only in CI).
target_compile_definitions(avateer-annotate PRIVATE AVATEER_DEFAULT_SHARED_DATA="${AVATEER_SHARED_DATA}")
avateer_program(train SOURCES train/main.cpp train/train_model.cpp
  LIBS avateer::trainer avateer::asm_core avateer::blendshapes nlohmann_json::nlohmann_json avateer_apps_common)
avateer_program(template SOURCES template/main.cpp template/preview.cpp
  LIBS avateer::blendshapes avateer::render nlohmann_json::nlohmann_json opencv_imgcodecs)
avateer_program(fit SOURCES fit/main.cpp LIBS avateer::asm_core opencv_imgcodecs opencv_imgproc)
avateer_program(eval SOURCES eval/main.cpp
  LIBS avateer::trainer avateer::asm_core avateer::blendshapes opencv_imgcodecs avateer_apps_common)
avateer_program(net SOURCES net/main.cpp net/recording_tools.cpp LIBS avateer::net avateer::data_schema nlohmann_json::nlohmann_json)

# avateer-track's preview window (track/preview.h), a library of its own so that it is tested
# apart (tests/apps/track_preview_test.cpp). The face is avatar-runtime's FaceAttachment.
add_library(avateer_track_preview STATIC track/preview.cpp)
target_link_libraries(avateer_track_preview PUBLIC avateer::blendshapes avateer::render opencv_core PRIVATE avateer::avatar_runtime opencv_imgproc)
target_include_directories(avateer_track_preview PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
avateer_program(track SOURCES track/main.cpp track/dump.cpp
  LIBS avateer::tracker avateer::net avateer::blendshapes avateer_track_preview avateer_apps_common)
# avateer-body: the body capturer (BVH, Kinect files, replays, OpenNI2/NiTE2) on the body channel.
avateer_program(body SOURCES body/main.cpp LIBS avateer::room avateer::avatar_runtime avateer::net avateer::data_schema)
# avateer-view: the renderer (every user's avatar, live or from a clip; docs/avatar/view.md).
avateer_program(view SOURCES view/main.cpp view/live.cpp view/offline.cpp view/output.cpp
  LIBS avateer_apps_common avateer::room avateer::avatar_runtime avateer::net avateer::blendshapes avateer::render opencv_imgcodecs opencv_imgproc opencv_videoio)
target_include_directories(avateer-view PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(avateer-view PRIVATE AVATEER_DEFAULT_SHARED_DATA="${AVATEER_SHARED_DATA}"
  AVATEER_DEFAULT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
