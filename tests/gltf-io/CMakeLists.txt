# gltf-io tests: unit (hand-built documents and glTF JSON, no data), data (the real avatars), and
# the "gltf" fuzzer (reader on untrusted bytes, then writer and reader again).
add_library(gltf_io_fixtures STATIC gltf_fixtures.cpp)
target_link_libraries(gltf_io_fixtures PUBLIC avateer::gltf_io nlohmann_json::nlohmann_json)

avateer_test(gltf_io LABELS unit
  SOURCES roundtrip_test.cpp geometry_test.cpp read_test.cpp malformed_test.cpp extensions_test.cpp
  LIBS gltf_io_fixtures)
avateer_test(gltf_io_data LABELS data
  SOURCES avatars_data_test.cpp
  LIBS avateer::gltf_io)

avateer_fuzzer(gltf SOURCES fuzz_gltf.cpp LIBS avateer::gltf_io)

# Regenerates fuzz/corpus/gltf/ (run by hand; see the file's header).
if(NOT AVATEER_SANITIZE)
  add_executable(gltf_io_write_seeds EXCLUDE_FROM_ALL write_gltf_seeds.cpp)
  target_link_libraries(gltf_io_write_seeds PRIVATE gltf_io_fixtures)
endif()
