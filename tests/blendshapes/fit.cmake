# The sparse fit (fit_sparse.h), the staged annotation fit (fit_annotation.h) and Algorithm 2
# (reconstruct_face.h). fit_sparse_cost_test.cpp also tests the private analytic cost
# (blendshapes/src/fit_sparse_cost.h).
avateer_test(blendshapes_fit LABELS unit
  SOURCES fit_sparse_test.cpp fit_sparse_cost_test.cpp fit_annotation_test.cpp reconstruct_face_test.cpp fit_default_template_test.cpp
  LIBS avateer::blendshapes)
if(TARGET test_blendshapes_fit)
  target_include_directories(test_blendshapes_fit PRIVATE ${CMAKE_SOURCE_DIR}/blendshapes/src)
endif()
avateer_test(blendshapes_fit_data LABELS data
  SOURCES fit_data_test.cpp
  LIBS avateer::blendshapes opencv_core opencv_imgcodecs)
# Identity is not read as expression (template_fit_data_test.cpp): faces68-large photos against their
# mirrors, franck's frames through dlib's predictor (the tracker's source), weights at bounds.
avateer_test(blendshapes_template_fit_data LABELS data
  SOURCES template_fit_data_test.cpp
  LIBS avateer::blendshapes avateer::tracker opencv_core opencv_imgcodecs)
