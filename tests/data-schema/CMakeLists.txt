avateer_test(data_schema LABELS unit
  SOURCES pts_test.cpp dlib_xml_test.cpp json_formats_test.cpp container_test.cpp wire_test.cpp landmark_coding_test.cpp check_test.cpp
  LIBS avateer::data_schema nlohmann_json::nlohmann_json)
avateer_test(data_schema_recording LABELS unit SOURCES recording_test.cpp LIBS avateer::data_schema)
avateer_test(data_schema_data LABELS data
  SOURCES public_formats_data_test.cpp
  LIBS avateer::data_schema)

# The JSON Schemas agree with the writers: Debian's python3-jsonschema validates what the C++
# writers produce (written first by the fixture test below) and refuses malformed variants.
if(NOT AVATEER_SANITIZE)
  find_program(AVATEER_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  set(examples ${CMAKE_CURRENT_BINARY_DIR}/schema-examples)
  add_test(NAME data_schema.json_schema_examples COMMAND write_seed_corpus ${examples})
  set_tests_properties(data_schema.json_schema_examples PROPERTIES LABELS unit FIXTURES_SETUP schema_examples)
  add_test(NAME data_schema.json_schemas_match_writers
    COMMAND ${AVATEER_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_json_schemas.py
            ${CMAKE_SOURCE_DIR}/data-schema/schemas ${examples})
  set_tests_properties(data_schema.json_schemas_match_writers PROPERTIES LABELS unit FIXTURES_REQUIRED schema_examples)
endif()
