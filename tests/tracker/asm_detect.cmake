# Which detector runs (asm_core/detect.h, landmarker.h): Landmarker picks its model's (unit); the
# tracker's dlib source and the trainer's box placement detect through asm-core (data).
avateer_test(asm_detect_landmarker LABELS unit
  SOURCES asm_detect_landmarker_test.cpp
  LIBS avateer::asm_core)
avateer_test(asm_detect_sources_data LABELS data
  SOURCES asm_detect_sources_data_test.cpp
  LIBS avateer::tracker avateer::trainer opencv_imgcodecs)
