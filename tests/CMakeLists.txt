# Tests: one folder per module plus integration/. Labels: unit, data (needs ../shared/data),
# gl (OpenGL via llvmpipe), gui, net, fuzz, slow. See cmake/avateer.cmake.
add_library(avateer_testing STATIC support/testing.cpp)
target_include_directories(avateer_testing PUBLIC support)
target_link_libraries(avateer_testing PUBLIC GTest::gtest)
# Defaults for this build; the environment variables of the same names override them.
target_compile_definitions(avateer_testing PRIVATE
  AVATEER_DEFAULT_SHARED_DATA="${AVATEER_SHARED_DATA}" AVATEER_DEFAULT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

foreach(dir data-schema numerics gltf-io render blendshapes net tracker trainer annotator avatar-runtime room apps integration)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
