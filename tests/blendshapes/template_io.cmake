# Template I/O: the OBJ reader/writer and load_obj_template, load_template / save_template over
# glTF and OBJ with manifests, the shipped MediaPipe manifest (data), and the "obj" fuzzer.
avateer_test(template_io LABELS unit
  SOURCES obj_io_test.cpp template_io_test.cpp
  LIBS avateer::blendshapes avateer::gltf_io)
avateer_test(template_io_data LABELS data
  SOURCES template_io_data_test.cpp mediapipe_manifest_data_test.cpp
  LIBS avateer::blendshapes avateer::gltf_io avateer::asm_core)
avateer_fuzzer(obj SOURCES fuzz_obj.cpp LIBS avateer::blendshapes)
# The issue-3 properties over every mesh (default, MediaPipe canonical, RobotExpressive head).
avateer_test(blendshapes_mesh_properties_data LABELS data
  SOURCES mesh_properties_data_test.cpp
  LIBS avateer::blendshapes opencv_core opencv_calib3d)
