# The sparse fit (fit_sparse.h) and Algorithm 2 (reconstruct_face.h).
avateer_test(blendshapes_fit LABELS unit
  SOURCES fit_sparse_test.cpp reconstruct_face_test.cpp fit_default_template_test.cpp
  LIBS avateer::blendshapes)
avateer_test(blendshapes_fit_data LABELS data
  SOURCES fit_data_test.cpp
  LIBS avateer::blendshapes opencv_core opencv_imgcodecs)
