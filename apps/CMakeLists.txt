# The programs a user runs: build/bin/avateer-<name>. Each answers --help (tested).
avateer_program(schema SOURCES schema/main.cpp LIBS avateer::data_schema)
avateer_program(annotate SOURCES annotate/main.cpp LIBS avateer::annotator)
avateer_program(train SOURCES train/main.cpp LIBS avateer::trainer)
avateer_program(template SOURCES template/main.cpp template/preview.cpp
  LIBS avateer::blendshapes avateer::render nlohmann_json::nlohmann_json opencv_imgcodecs)
