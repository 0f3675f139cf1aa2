# avatar-runtime tests: unit (hand-written BVH texts), data (the shared BVH clips), and the
# libFuzzer target for the BVH reader (seed corpus: fuzz/corpus/bvh/).
avateer_test(avatar_runtime LABELS unit
  SOURCES bvh_reader_test.cpp bvh_kinematics_test.cpp
  LIBS avateer::avatar_runtime)
avateer_test(avatar_runtime_data LABELS data
  SOURCES bvh_data_test.cpp
  LIBS avateer::avatar_runtime)
avateer_fuzzer(bvh SOURCES fuzz_bvh.cpp LIBS avateer::avatar_runtime)
# Algorithm 1 (retarget.h): unit tests on synthetic rigs; data tests on every shared clip.
avateer_test(avatar_runtime_retarget LABELS unit
  SOURCES retarget_test.cpp retarget_options_test.cpp
  LIBS avateer::avatar_runtime)
avateer_test(avatar_runtime_retarget_data LABELS data
  SOURCES retarget_data_test.cpp
  LIBS avateer::avatar_runtime)
# retarget_legacy.h (the pre-split Algorithm 1, for the bit-identity test) uses the private
# retarget_extras.h.
if(TARGET test_avatar_runtime_retarget_data)
  target_include_directories(test_avatar_runtime_retarget_data PRIVATE ${CMAKE_SOURCE_DIR}/avatar-runtime/src)
endif()
# Body sources (skeleton.h, bvh_skeleton.h, kinect.h, body_source.h, openni.h): unit tests on
# hand-written inputs, data tests on every shared BVH and Kinect clip, and a fuzzer for the three
# Kinect readers and the joint-map reader (seed corpus fuzz/corpus/kinect/, first byte = parser).
avateer_test(avatar_runtime_body LABELS unit
  SOURCES skeleton_test.cpp bvh_skeleton_test.cpp kinect_reader_test.cpp body_source_test.cpp
  LIBS avateer::avatar_runtime)
avateer_test(avatar_runtime_body_data LABELS data
  SOURCES bvh_skeleton_data_test.cpp kinect_data_test.cpp
  LIBS avateer::avatar_runtime)
avateer_fuzzer(kinect SOURCES fuzz_kinect.cpp LIBS avateer::avatar_runtime)
# The renderer's scene, face and HUD (scene.h, face_attachment.h, hud.h): the null backend (unit),
# the face drawn on EGL (gl), and the CMU walk on the shared avatars plus a timing line (gl, data).
avateer_test(avatar_scene LABELS unit
  SOURCES scene_test.cpp face_attachment_test.cpp
  LIBS avateer::avatar_runtime opencv_imgcodecs)
avateer_test(avatar_scene_gl LABELS gl data
  SOURCES scene_gl_test.cpp face_attachment_test.cpp
  LIBS avateer::avatar_runtime opencv_imgcodecs opencv_imgproc)
if(TARGET test_avatar_scene_gl)
  target_compile_definitions(test_avatar_scene_gl PRIVATE AVATEER_FACE_GL=1)
endif()
# Avatars (avatar.h, skinning.h): unit tests on avatars written here (VRM 1.0 / 0.x, bone maps,
# name rules, posing); data tests on the shared avatars with the repo's bone-maps/; the bone-map
# fuzzer (seed corpus fuzz/corpus/bone_map/).
avateer_test(avatar LABELS unit
  SOURCES avatar_test.cpp
  LIBS avateer::avatar_runtime nlohmann_json::nlohmann_json)
avateer_test(avatar_data LABELS data
  SOURCES avatar_data_test.cpp skinning_test.cpp
  LIBS avateer::avatar_runtime)
avateer_fuzzer(bone_map SOURCES fuzz_bone_map.cpp LIBS avateer::avatar_runtime)
# GPU skinning (render's GLSL, read back by transform feedback) against the CPU reference on every
# shared avatar (gl, data).
avateer_test(avatar_skinning_gl LABELS gl data
  SOURCES skinning_gpu_cpu_test.cpp
  LIBS avateer::avatar_runtime avateer::render)
# The generated walk (body_source.h: synthetic_walk_source): bones, facing, the gait, options.
avateer_test(avatar_runtime_body_synthetic LABELS unit
  SOURCES body_synthetic_test.cpp
  LIBS avateer::avatar_runtime)
