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

  # A Python consumer written from data-schema/docs alone (data-schema/python/avateer_wire.py, on
  # the classes flatc --python generates) decodes a recording as the C++ decoders do
  # (avateer-net dump): a generated recording (unit), and one made from real data (data).
  add_executable(write_wire_sample write_wire_sample.cpp)
  target_link_libraries(write_wire_sample PRIVATE avateer::data_schema avateer::net)
  set_target_properties(write_wire_sample PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  set(consumer_args ${CMAKE_CURRENT_SOURCE_DIR}/python_consumer_test.py --generated ${AVATEER_WIRE_PYTHON_DIR}
      --consumer ${CMAKE_SOURCE_DIR}/data-schema/python --net $<TARGET_FILE:avateer-net>)
  add_test(NAME data_schema.python_consumer_generated
    COMMAND ${AVATEER_PYTHON3} ${consumer_args} --work ${CMAKE_CURRENT_BINARY_DIR}/python-consumer-generated
            --sample $<TARGET_FILE:write_wire_sample>)
  add_test(NAME data_schema.python_consumer_real_data
    COMMAND ${AVATEER_PYTHON3} ${consumer_args} --work ${CMAKE_CURRENT_BINARY_DIR}/python-consumer-real
            --track $<TARGET_FILE:avateer-track> --body $<TARGET_FILE:avateer-body> --data ${AVATEER_SHARED_DATA})
  set_tests_properties(data_schema.python_consumer_generated PROPERTIES LABELS unit TIMEOUT 120)
  set_tests_properties(data_schema.python_consumer_real_data PROPERTIES LABELS data TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
