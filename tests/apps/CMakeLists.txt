# The programs in apps/, run as a user runs them: the real binary ($<TARGET_FILE:...>), its exit
# status, stdout, stderr and the files it writes.
add_library(avateer_test_run_program STATIC run_program.cpp)
target_include_directories(avateer_test_run_program PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# avateer-template: generate / inspect / argument checks (unit), the MediaPipe mesh (data),
# preview images (gl).
set(template_bin AVATEER_TEMPLATE_BIN="$<TARGET_FILE:avateer-template>")
avateer_test(app_template LABELS unit
  SOURCES template_cli_test.cpp
  LIBS avateer_test_run_program nlohmann_json::nlohmann_json)
avateer_test(app_template_data LABELS data
  SOURCES template_data_test.cpp
  LIBS avateer_test_run_program nlohmann_json::nlohmann_json)
avateer_test(app_template_gl LABELS gl
  SOURCES template_preview_test.cpp
  LIBS avateer_test_run_program opencv_core opencv_imgcodecs)
foreach(t app_template app_template_data app_template_gl)
  if(TARGET test_${t})  # the sanitizer build registers no gl tests
    target_compile_definitions(test_${t} PRIVATE ${template_bin})
    add_dependencies(test_${t} avateer-template)
  endif()
endforeach()

# avateer-annotate auto / flip on synthetic photos (unit): --out, bad input, read-only folders and
# the shared data refused.
avateer_test(app_annotate LABELS unit
  SOURCES annotate_cli_test.cpp
  LIBS avateer_test_run_program avateer::blendshapes avateer::data_schema nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
if(TARGET test_app_annotate)
  target_compile_definitions(test_app_annotate PRIVATE AVATEER_ANNOTATE_BIN="$<TARGET_FILE:avateer-annotate>")
  add_dependencies(test_app_annotate avateer-annotate)
endif()

# avateer-train / avateer-fit / avateer-eval on real photos (data). It trains a model on real photos,
# so it stays out of the sanitizer build (NO_SANITIZE, cmake/avateer.cmake): 106 s there against
# 7 s here; the trainer's unit tests run its code under the sanitizers.
avateer_test(app_asm_data LABELS data NO_SANITIZE
  SOURCES asm_cli_data_test.cpp
  LIBS avateer_test_run_program avateer::data_schema nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
if(TARGET test_app_asm_data)
  target_compile_definitions(test_app_asm_data PRIVATE AVATEER_TRAIN_BIN="$<TARGET_FILE:avateer-train>"
    AVATEER_FIT_BIN="$<TARGET_FILE:avateer-fit>" AVATEER_EVAL_BIN="$<TARGET_FILE:avateer-eval>")
  add_dependencies(test_app_asm_data avateer-train avateer-fit avateer-eval)
endif()

# avateer-eval on a few faces68-large crops with broken files (data): --data, bad input counted,
# --faces-json in the dataset's fold assignment.
avateer_test(app_eval_data LABELS data
  SOURCES eval_cli_data_test.cpp
  LIBS avateer_test_run_program avateer::trainer nlohmann_json::nlohmann_json)
if(TARGET test_app_eval_data)
  target_compile_definitions(test_app_eval_data PRIVATE AVATEER_EVAL_BIN="$<TARGET_FILE:avateer-eval>")
  add_dependencies(test_app_eval_data avateer-eval)
endif()

# avateer-net against a real nats-server (net): the shared local server, who, record, replay, stats.
avateer_test(app_net LABELS net SOURCES net_cli_test.cpp LIBS avateer_test_run_program avateer::data_schema)
if(TARGET test_app_net)
  target_compile_definitions(test_app_net PRIVATE AVATEER_NET_BIN="$<TARGET_FILE:avateer-net>"
    AVATEER_TEST_PUBLISHER="$<TARGET_FILE:test_net_publisher>")
  add_dependencies(test_app_net avateer-net test_net_publisher)
endif()

# avateer-track's preview window (apps/track/preview.h), offscreen on EGL (gl); its one window test
# skips without a display.
avateer_test(track_preview LABELS gl
  SOURCES track_preview_test.cpp
  LIBS avateer_track_preview avateer::blendshapes opencv_core)
# The same preview on the real video, through avateer-track --screenshot (gl, data).
avateer_test(track_preview_video LABELS gl data
  SOURCES track_preview_video_test.cpp
  LIBS avateer_test_run_program avateer_track_preview avateer::blendshapes opencv_core opencv_imgcodecs)
if(TARGET test_track_preview_video)
  target_compile_definitions(test_track_preview_video PRIVATE AVATEER_TRACK_BIN="$<TARGET_FILE:avateer-track>")
  add_dependencies(test_track_preview_video avateer-track)
endif()

# avateer-track end to end on the real video (data): sources, dump, filter, bad input; one run
# publishes through the private nats-server the program starts.
avateer_test(app_track_data LABELS data
  SOURCES track_cli_test.cpp
  LIBS avateer_test_run_program avateer::data_schema opencv_core opencv_imgcodecs opencv_videoio)
if(TARGET test_app_track_data)
  target_compile_definitions(test_app_track_data PRIVATE AVATEER_TRACK_BIN="$<TARGET_FILE:avateer-track>"
    AVATEER_TRAIN_BIN="$<TARGET_FILE:avateer-train>")
  add_dependencies(test_app_track_data avateer-track avateer-train)
endif()

# avateer-body end to end: --offline on the shared clips and bad input (data); publishing to a
# private nats-server and through the shared one (net). One source file, built twice.
avateer_test(app_body LABELS data
  SOURCES body_cli_test.cpp
  LIBS avateer_test_run_program avateer::data_schema)
avateer_test(app_body_net LABELS net
  SOURCES body_cli_test.cpp
  LIBS avateer_test_run_program avateer::data_schema avateer::net)
foreach(t app_body app_body_net)
  if(TARGET test_${t})
    target_compile_definitions(test_${t} PRIVATE AVATEER_BODY_BIN="$<TARGET_FILE:avateer-body>")
    add_dependencies(test_${t} avateer-body)
  endif()
endforeach()
if(TARGET test_app_body_net)
  target_compile_definitions(test_app_body_net PRIVATE AVATEER_BODY_NET_TESTS=1 AVATEER_NATS_SERVER="${NATS_SERVER}")
  target_include_directories(test_app_body_net PRIVATE ${CMAKE_SOURCE_DIR}/tests/net)
endif()

# avateer-view: bad inputs (unit); offline frames from a clip, a face recording, the CMU walk (data)
# and users joining and leaving a room on a private nats-server (net), all gl.
avateer_test(app_view LABELS unit SOURCES view_cli_test.cpp LIBS avateer_test_run_program)
avateer_test(app_view_gl LABELS gl data net SOURCES view_cli_test.cpp
  LIBS avateer_test_run_program avateer::render avateer::blendshapes avateer::data_schema avateer::net opencv_imgcodecs opencv_imgproc)
foreach(t app_view app_view_gl)
  if(TARGET test_${t})
    target_compile_definitions(test_${t} PRIVATE AVATEER_VIEW_BIN="$<TARGET_FILE:avateer-view>")
    add_dependencies(test_${t} avateer-view)
  endif()
endforeach()
if(TARGET test_app_view_gl)
  target_compile_definitions(test_app_view_gl PRIVATE AVATEER_VIEW_GL=1)
endif()
