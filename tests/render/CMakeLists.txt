# render tests: unit (null backend, matrices, mesh checks; no GL), gl (EGL surfaceless on
# llvmpipe), gui (a GLFW window; run under xvfb-run).
avateer_test(render_unit LABELS unit
  SOURCES camera_test.cpp mesh_test.cpp null_device_test.cpp
  LIBS avateer::render opencv_imgcodecs)
avateer_test(render_gl LABELS gl
  SOURCES gl_device_test.cpp gl_draw_test.cpp
  LIBS avateer::render opencv_imgcodecs)
avateer_test(render_gui LABELS gui
  SOURCES glfw_window_test.cpp x11_keys.cpp
  LIBS avateer::render)
# Key events sent through Xlib (x11_keys.h), when its headers are installed; the key test skips
# without them.
find_package(X11 QUIET)
if(TARGET test_render_gui AND X11_FOUND)
  target_link_libraries(test_render_gui PRIVATE glfw X11::X11)
  target_compile_definitions(test_render_gui PRIVATE AVATEER_TEST_X11_KEYS=1)
endif()
avateer_test(render_skinning_unit LABELS unit
  SOURCES skinning_unit_test.cpp
  LIBS avateer::render)
avateer_test(render_skinning_gl LABELS gl
  SOURCES skinning_gl_test.cpp
  LIBS avateer::render)
