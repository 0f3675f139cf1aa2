# room: a shared room as a library, above avatar-runtime and net: the body capturer's sending side
# (BodyPublisher, beside the tracker's FacePublisher) and the room renderer.
file(GLOB room_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
avateer_module(room
  SOURCES ${room_sources}
  PUBLIC_DEPS avateer::avatar_runtime avateer::net avateer::data_schema
  PRIVATE_DEPS)
