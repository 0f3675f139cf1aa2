# render tests: unit (null backend, matrices, mesh checks; no GL), gl (EGL surfaceless on
# llvmpipe), gui (a GLFW window; run under xvfb-run).
avateer_test(render_unit LABELS unit
  SOURCES camera_test.cpp mesh_test.cpp null_device_test.cpp
  LIBS avateer::render opencv_imgcodecs)
avateer_test(render_gl LABELS gl
  SOURCES gl_device_test.cpp gl_draw_test.cpp
  LIBS avateer::render opencv_imgcodecs)
avateer_test(render_gui LABELS gui
  SOURCES glfw_window_test.cpp
  LIBS avateer::render)
avateer_test(render_skinning_unit LABELS unit
  SOURCES skinning_unit_test.cpp
  LIBS avateer::render)
avateer_test(render_skinning_gl LABELS gl
  SOURCES skinning_gl_test.cpp
  LIBS avateer::render)
