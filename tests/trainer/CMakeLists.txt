# trainer tests. Each part keeps its test targets in its own <part>.cmake here.
avateer_test(trainer LABELS unit SOURCES procrustes_test.cpp LIBS avateer::trainer)
avateer_test(trainer_data LABELS data SOURCES trainer_data_test.cpp LIBS avateer::trainer)
file(GLOB parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${parts})
  include(${part})
endforeach()
