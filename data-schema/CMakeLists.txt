# data-schema: every file and wire format, its validation, reading and writing.
# The FlatBuffers schemas are compiled by flatc at build time; the generated headers stay private.
set(fbs_dir ${CMAKE_CURRENT_SOURCE_DIR}/schemas/wire)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(fbs_files common skeleton_frame face_frame texture_frame channel_announce)
set(gen_headers)
foreach(f ${fbs_files})
  list(APPEND gen_headers ${gen_dir}/${f}_generated.h)
endforeach()
list(TRANSFORM fbs_files PREPEND ${fbs_dir}/ OUTPUT_VARIABLE fbs_paths)
list(TRANSFORM fbs_paths APPEND .fbs)
add_custom_command(
  OUTPUT ${gen_headers}
  COMMAND ${FLATC} --cpp --scoped-enums -o ${gen_dir} -I ${fbs_dir} ${fbs_paths}
  DEPENDS ${fbs_paths}
  COMMENT "flatc: data-schema wire messages")
add_custom_target(avateer_wire_headers DEPENDS ${gen_headers})

# The same schemas as Python classes (package avateer.wire, for Debian's python3-flatbuffers), in
# build/data-schema/python/: what data-schema/python/avateer_wire.py reads messages with. Not
# committed; the Release build makes them for tests/data-schema/python_consumer_test.py.
if(NOT AVATEER_SANITIZE)
  set(AVATEER_WIRE_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR}/python CACHE INTERNAL "flatc --python output")
  set(py_stamp ${AVATEER_WIRE_PYTHON_DIR}/avateer/wire/flatc.stamp)
  add_custom_command(
    OUTPUT ${py_stamp}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${AVATEER_WIRE_PYTHON_DIR}/avateer
    COMMAND ${FLATC} --python -o ${AVATEER_WIRE_PYTHON_DIR} -I ${fbs_dir} ${fbs_paths}
    COMMAND ${CMAKE_COMMAND} -E touch ${py_stamp}
    DEPENDS ${fbs_paths}
    COMMENT "flatc --python: data-schema wire messages")
  add_custom_target(avateer_wire_python ALL DEPENDS ${py_stamp})
endif()

avateer_module(data_schema
  SOURCES
    src/result.cpp
    src/check.cpp
    src/files.cpp
    src/names.cpp
    src/ibug_pts.cpp
    src/dlib_xml.cpp
    src/template_manifest.cpp
    src/annotation.cpp
    src/dataset.cpp
    src/model_container.cpp
    src/landmark_packing.cpp
    src/wire_skeleton.cpp
    src/wire_face.cpp
    src/wire_announce.cpp
    src/recording.cpp
    ${gen_headers}
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json pugixml::pugixml flatbuffers::flatbuffers ZLIB::ZLIB OpenSSL::Crypto)
target_include_directories(avateer_data_schema PRIVATE ${gen_dir})
add_dependencies(avateer_data_schema avateer_wire_headers)
