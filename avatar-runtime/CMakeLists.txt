# avatar-runtime: the 17-joint skeleton and its body sources (BVH, Kinect recordings, replays, a
# synthetic walk, OpenNI2/NiTE2 by dlopen), Algorithm 1 retargeting (src/algorithm1_retarget.cpp),
# glTF / VRM avatars and the CPU reference skinning, and the renderer (scene, face, HUD).
# Public headers: include/avateer/avatar_runtime/ (see each header's manual).
avateer_module(avatar_runtime
  SOURCES
    src/bvh.cpp
    src/bvh_kinematics.cpp
    src/bvh_reader.cpp
    src/bvh_text.cpp
    src/algorithm1_retarget.cpp
    src/torso_frame.cpp
    src/retarget_extras.cpp
    src/skeleton.cpp
    src/joint_names.cpp
    src/bvh_skeleton.cpp
    src/kinect_reader.cpp
    src/body_source.cpp
    src/body_source_open.cpp
    src/openni_dlopen.cpp
    src/avatar_loader.cpp
    src/bone_map.cpp
    src/rig_names.cpp
    src/vrm_humanoid.cpp
    src/pose_avatar.cpp
    src/cpu_skinning.cpp
    src/body_synthetic.cpp
  PUBLIC_DEPS avateer::data_schema avateer::numerics avateer::gltf_io Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# The renderer's scene (scene.h), the live face on the avatar (face_attachment.h) and the HUD (hud.h).
target_sources(avateer_avatar_runtime PRIVATE src/scene.cpp src/scene_gpu.cpp src/scene_capsule_man.cpp
  src/face_attachment.cpp src/hud.cpp)
target_link_libraries(avateer_avatar_runtime PUBLIC avateer::render avateer::blendshapes opencv_core
  PRIVATE opencv_imgcodecs opencv_imgproc)
