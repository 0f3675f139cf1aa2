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
