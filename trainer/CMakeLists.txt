# trainer: datasets, flip augmentation, GPA, PCA, profile training, evaluation. Sources: every src/*.cpp.
file(GLOB trainer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
avateer_module(trainer
  SOURCES ${trainer_sources}
  PUBLIC_DEPS avateer::asm_core avateer::blendshapes avateer::data_schema Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
