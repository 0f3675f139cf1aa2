avateer_test(annotator LABELS unit SOURCES annotator_test.cpp export68_test.cpp LIBS avateer::annotator avateer::blendshapes opencv_core opencv_imgcodecs)
avateer_test(annotator_data LABELS data SOURCES annotator_data_test.cpp LIBS avateer::annotator)
avateer_test(annotator_auto_fit_data LABELS data SOURCES auto_fit_data_test.cpp
  LIBS avateer::annotator avateer::blendshapes avateer::trainer avateer::asm_core opencv_core opencv_imgcodecs)
