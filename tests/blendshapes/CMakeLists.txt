# blendshapes tests. Each part of the module keeps its test targets in its own <part>.cmake here.
avateer_test(blendshapes LABELS unit
  SOURCES projection_test.cpp face_template_test.cpp posing_test.cpp
  LIBS avateer::blendshapes opencv_core opencv_calib3d)
file(GLOB parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${parts})
  include(${part})
endforeach()
# Expression weights by bounded least squares (expression_weights.h).
avateer_test(blendshapes_expression_weights LABELS unit
  SOURCES expression_weights_test.cpp
  LIBS avateer::blendshapes)
