# The ASM's profiles, search and detection (asm_core/profile.h, search.h, detect.h).
avateer_test(asm_search LABELS unit
  SOURCES asm_profile_test.cpp asm_search_test.cpp asm_detect_test.cpp asm_cascade_test.cpp
  LIBS avateer::asm_core opencv_imgproc)
avateer_test(asm_detect_data LABELS data
  SOURCES asm_detect_data_test.cpp
  LIBS avateer::asm_core opencv_imgcodecs opencv_imgproc)
