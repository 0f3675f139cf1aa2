# annotator: the window over the face template (app.h: GLFW + OpenGL 3.3 through render/, Dear
# ImGui), its editing model (edit_session.h) and its headless parts: photo folders, imports and
# exports of annotations, the auto-fit (dlib or an avateer model, then the template fit) and folder
# flips. The sparse sources (dlib, avateer models) are the tracker's; GLFW and Dear ImGui by src/gui_*.cpp only.
avateer_module(annotator
  SOURCES src/photo_folder.cpp src/import_export.cpp src/auto_fit.cpp src/flip_folder.cpp src/vertex_drag.cpp src/edit_session.cpp
    src/gui_app.cpp src/gui_panels.cpp src/gui_canvas.cpp src/gui_overlay.cpp src/gui_pose.cpp src/gui_input.cpp
    src/gui_script.cpp src/gui_script_player.cpp
  PUBLIC_DEPS avateer::data_schema avateer::blendshapes avateer::tracker opencv_core
  PRIVATE_DEPS avateer::asm_core avateer::render opencv_imgcodecs opencv_imgproc PkgConfig::IMGUI glfw OpenGL::OpenGL ${CMAKE_DL_LIBS})
