# tracker and ASM core tests. Each part keeps its test targets in its own <part>.cmake here.
avateer_test(tracker_data LABELS data SOURCES video_source_data_test.cpp LIBS avateer::tracker)
file(GLOB parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${parts})
  include(${part})
endforeach()
