avateer_test(annotator LABELS unit SOURCES annotator_test.cpp export68_test.cpp LIBS avateer::annotator avateer::blendshapes opencv_core opencv_imgcodecs)
# The "pts" source of the auto-fit against the trainer's densification (the same function).
avateer_test(annotator_auto_fit LABELS unit SOURCES auto_fit_test.cpp
  LIBS avateer::annotator avateer::blendshapes avateer::trainer opencv_core opencv_imgcodecs opencv_imgproc)
avateer_test(annotator_data LABELS data SOURCES annotator_data_test.cpp LIBS avateer::annotator)
avateer_test(annotator_edit LABELS unit SOURCES edit_session_test.cpp edit_session_undo_test.cpp LIBS avateer::annotator avateer::blendshapes opencv_core)
avateer_test(annotator_auto_fit_data LABELS data SOURCES auto_fit_data_test.cpp
  LIBS avateer::annotator avateer::blendshapes avateer::trainer avateer::asm_core opencv_core opencv_imgcodecs)
# The window (annotator/app.h) under Xvfb: scripted input on real photos, kill -9 crash safety (gui).
avateer_test(annotator_auto_fit_heldout_data LABELS data NO_SANITIZE SOURCES auto_fit_heldout_data_test.cpp
  LIBS avateer::annotator avateer::blendshapes avateer::trainer avateer::asm_core opencv_core opencv_imgcodecs)
avateer_test(annotator_gui LABELS gui SOURCES gui_test.cpp crash_test.cpp
  LIBS avateer::annotator avateer::blendshapes avateer_test_run_program opencv_core opencv_imgcodecs)
if(TARGET test_annotator_gui)
  target_compile_definitions(test_annotator_gui PRIVATE AVATEER_ANNOTATE_BIN="$<TARGET_FILE:avateer-annotate>")
  add_dependencies(test_annotator_gui avateer-annotate)
endif()
# The script parser on untrusted bytes (corpus fuzz/corpus/annotator_script/).
avateer_fuzzer(annotator_script SOURCES fuzz_annotator_script.cpp LIBS avateer::annotator)
avateer_test(annotator_gui_unit LABELS unit SOURCES gui_unit_test.cpp LIBS avateer::annotator avateer::blendshapes avateer::render PkgConfig::IMGUI glfw)
if(TARGET test_annotator_gui_unit)
  target_include_directories(test_annotator_gui_unit PRIVATE ${PROJECT_SOURCE_DIR}/annotator/src)
endif()
