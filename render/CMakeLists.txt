# render: the GL layer (EGL surfaceless or GLFW contexts, meshes, textures, programs, readback, a
# null backend). GL, EGL and GLFW stay inside src/; the public headers use Eigen and cv::Mat only.
avateer_module(render
  SOURCES
    src/camera.cpp
    src/mesh.cpp
    src/program.cpp
    src/device.cpp
    src/device_draw.cpp
    src/device_skinning.cpp
    src/null_backend.cpp
    src/gl_backend.cpp
    src/gl_program.cpp
    src/gl_skinning.cpp
    src/egl_context.cpp
    src/glfw_context.cpp
  PUBLIC_DEPS avateer::data_schema Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgcodecs OpenGL::OpenGL OpenGL::EGL glfw)
