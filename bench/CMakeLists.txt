# Benchmarks (Google Benchmark), not part of the test suite. Each bench runs its peer side by side
# in the same run where one exists, and reports ratios. Run: build/bench/bench_<name>.
find_package(benchmark REQUIRED)

function(avateer_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(bench_${name} ${B_SOURCES})
  target_link_libraries(bench_${name} PRIVATE ${B_LIBS} benchmark::benchmark)
  set_target_properties(bench_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

avateer_bench(wire SOURCES wire_bench.cpp LIBS avateer::data_schema flatbuffers::flatbuffers)
target_include_directories(bench_wire PRIVATE ${CMAKE_SOURCE_DIR}/tests/data-schema ${CMAKE_BINARY_DIR}/data-schema/generated)
add_dependencies(bench_wire avateer_wire_headers)

# dlib, the 68-point peer (libdlib-dev's CMake config; dlib is included by dlib_peer.cpp only).
# bench_dlib_peer times dlib on ../shared/data/faces68; bench_dlib_peer [--data DIR...] [--folds 5]
# cross-validates dlib's trainer on any data in avateer-eval's folds (trainer/folds.h, evaluation.h).
find_package(dlib REQUIRED)
add_library(avateer_dlib_peer STATIC dlib_peer.cpp dlib_peer_faces.cpp)   # compiled once for both benches
target_link_libraries(avateer_dlib_peer PUBLIC avateer::trainer dlib::dlib opencv_imgproc opencv_imgcodecs)
avateer_bench(dlib_peer
  SOURCES dlib_peer_bench.cpp dlib_peer_folds.cpp
  LIBS avateer_dlib_peer)
target_compile_definitions(bench_dlib_peer PRIVATE AVATEER_DEFAULT_SHARED_DATA="${AVATEER_SHARED_DATA}")

# Our 68-point and dense ASMs against dlib's predictor, fit time per face (bench_asm).
avateer_bench(asm SOURCES asm_bench.cpp
  LIBS avateer_dlib_peer avateer::asm_core avateer::blendshapes)
target_compile_definitions(bench_asm PRIVATE AVATEER_DEFAULT_SHARED_DATA="${AVATEER_SHARED_DATA}")

# Face detection (bench_detect): dlib's HOG detector (asm_core::FaceDetector, its upsampling rule,
# 1x only, 2x only) beside the Haar cascade, ms per image on franck.mp4 frames and faces68 photos;
# bench_detect --recall: recall on faces68 and faces68-large.
avateer_bench(detect SOURCES detect_bench.cpp LIBS avateer::asm_core avateer::trainer opencv_imgcodecs opencv_videoio)
target_compile_definitions(bench_detect PRIVATE AVATEER_DEFAULT_SHARED_DATA="${AVATEER_SHARED_DATA}")

# Our NATS channels against raw libnats on a private nats-server (bench_net): latency, fan-out,
# bytes per FaceFrame.
avateer_bench(net SOURCES net_bench.cpp net_bench_fanout.cpp LIBS avateer::net avateer::blendshapes PkgConfig::NATS)

# Live facial tracking on real face videos (bench_track): a model (--model, or a dense one trained
# at start-up) and the embedded default against dlib's detector + predictor per frame, in one pass
# per clip (franck.mp4, --video, --liveportrait); a table per clip and case, a summary, --json.
avateer_bench(track SOURCES track_bench.cpp track_bench_report.cpp
  LIBS avateer_dlib_peer avateer::tracker avateer::trainer avateer::blendshapes avateer::data_schema nlohmann_json::nlohmann_json)
target_compile_definitions(bench_track PRIVATE AVATEER_DEFAULT_SHARED_DATA="${AVATEER_SHARED_DATA}")

# Algorithm 1 (bench_retarget): Retargeter::retarget per skeleton, each option, against the bare
# paper with Eigen's FromTwoVectors.
avateer_bench(retarget SOURCES retarget_bench.cpp LIBS avateer::avatar_runtime)
target_include_directories(bench_retarget PRIVATE ${CMAKE_SOURCE_DIR}/tests/avatar-runtime)

# The renderer offscreen (bench_render): frames per second for 1, 10 and 50 walking avatars, GLSL
# skinning against CPU skinning in the same run.
avateer_bench(render SOURCES render_bench.cpp LIBS avateer::avatar_runtime avateer::render)
target_compile_definitions(bench_render PRIVATE AVATEER_DEFAULT_SHARED_DATA="${AVATEER_SHARED_DATA}")

# The CPU reference skinning (bench_skinning): skinned vertices per second on each shared avatar
# (positions, normals, morphed positions) and pose_avatar per avatar.
avateer_bench(skinning SOURCES skinning_bench.cpp LIBS avateer::avatar_runtime)
target_compile_definitions(bench_skinning PRIVATE AVATEER_DEFAULT_SHARED_DATA="${AVATEER_SHARED_DATA}"
                                                  AVATEER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Training at scale (bench_train_scale): the 68-point and dense models on all of faces68-large, each
# in its own process (wall time, peak memory), then their fit time per face against dlib's predict.
avateer_bench(train_scale SOURCES train_scale_bench.cpp
  LIBS avateer_dlib_peer avateer::asm_core avateer::blendshapes avateer::trainer avateer_apps_common opencv_imgcodecs)
target_compile_definitions(bench_train_scale PRIVATE AVATEER_DEFAULT_SHARED_DATA="${AVATEER_SHARED_DATA}")

# The template fit's mirror consistency, identity stability and bounds (bench_template_fit): every
# faces68-large photo and its mirror, franck's frames through dlib, the per-frame fit cost.
avateer_bench(template_fit SOURCES template_fit_bench.cpp LIBS avateer::tracker avateer::blendshapes opencv_imgcodecs opencv_videoio)
target_include_directories(bench_template_fit PRIVATE ${CMAKE_SOURCE_DIR}/tests/blendshapes)
target_compile_definitions(bench_template_fit PRIVATE AVATEER_DEFAULT_SHARED_DATA="${AVATEER_SHARED_DATA}")
# The per-frame solvers after the landmarks (expression weights, head pose), timed here rather than
# in the test suite.
avateer_bench(face_solvers SOURCES face_solvers_bench.cpp LIBS avateer::tracker avateer::blendshapes)

# avateer-track's preview window offscreen (bench_track_preview): TrackPreview::show per frame at
# 1280 x 480 (moved from the preview's test: timing lives here, not in the suite).
avateer_bench(track_preview SOURCES track_preview_bench.cpp LIBS avateer_track_preview avateer::blendshapes opencv_core)
