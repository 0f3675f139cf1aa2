# The ASM core: the model type, its search and face detection (no capture, no network), linked by
# trainer/ and annotator/ too. Sources: every src/*.cpp. dlib (libdlib-dev's CMake config) is a
# private dependency: its HOG face detector is included by src/detect_dlib.cpp only.
find_package(dlib REQUIRED)
file(GLOB asm_core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
avateer_module(asm_core
  SOURCES ${asm_core_sources}
  PUBLIC_DEPS avateer::data_schema avateer::numerics Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_objdetect nlohmann_json::nlohmann_json dlib::dlib)
avateer_unsanitized_sources(src/detect_dlib.cpp)  # dlib's HOG detector (cmake/avateer.cmake)
