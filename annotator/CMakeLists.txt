# annotator: the GUI over the template (a later issue) and its headless parts: photo folders,
# imports and exports of annotations, the auto-fit (dlib or an avateer model, then the template
# fit) and folder flips. dlib is included by src/dlib_source.cpp only.
find_package(dlib REQUIRED)
avateer_module(annotator
  SOURCES src/photo_folder.cpp src/import_export.cpp src/auto_fit.cpp src/dlib_source.cpp src/flip_folder.cpp
  PUBLIC_DEPS avateer::data_schema avateer::blendshapes opencv_core
  PRIVATE_DEPS avateer::asm_core opencv_imgcodecs opencv_imgproc dlib::dlib)
