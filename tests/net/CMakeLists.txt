# net tests. unit: subjects and option checks, no network. net: each test starts its own
# nats-server (LocalServer, a port the server picks) and stops it; safe under ctest -j.
avateer_test(net_unit LABELS unit
  SOURCES channel_test.cpp options_test.cpp stream_stats_test.cpp asset_chunks_test.cpp
  LIBS avateer::net)

# A helper process for the cross-process test: publishes N frames to a URL and exits.
add_executable(test_net_publisher publisher_main.cpp)
target_link_libraries(test_net_publisher PRIVATE avateer::net)
set_target_properties(test_net_publisher PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

avateer_test(net LABELS net
  SOURCES server_test.cpp client_test.cpp typed_test.cpp cross_process_test.cpp presence_test.cpp assets_test.cpp recording_test.cpp security_test.cpp nkey_login_test.cpp
  LIBS avateer::net)
if(TARGET test_net)  # not registered in the sanitizer build (net tests are not unit tests)
  target_compile_definitions(test_net PRIVATE
    AVATEER_NATS_SERVER="${NATS_SERVER}"
    AVATEER_TEST_PUBLISHER="$<TARGET_FILE:test_net_publisher>")
  add_dependencies(test_net test_net_publisher)
endif()

avateer_fuzzer(channel_subject SOURCES fuzz_channel_subject.cpp LIBS avateer::net)
avateer_fuzzer(asset_request SOURCES fuzz_asset_request.cpp LIBS avateer::net)
avateer_fuzzer(seed_file SOURCES fuzz_seed_file.cpp LIBS avateer::net)

# The shared local nats-server (net/shared_server.h): each test uses its own runtime folder.
avateer_test(net_shared LABELS net SOURCES shared_server_test.cpp LIBS avateer::net avateer::data_schema)
avateer_fuzzer(shared_state SOURCES fuzz_shared_state.cpp LIBS avateer::net)

# kill -9 of the server mid-stream, default reconnect options; per-channel statistics (net).
avateer_test(net_reconnect LABELS net SOURCES reconnect_stream_test.cpp channel_stats_test.cpp LIBS avateer::net)
if(TARGET test_net_reconnect)
  target_compile_definitions(test_net_reconnect PRIVATE AVATEER_NATS_SERVER="${NATS_SERVER}")
endif()

# Topologies (net/configs): a hub and two leaf sites in network namespaces, and the cluster example.
# Needs root for `ip netns` (skips otherwise). The site helpers publish / render inside a namespace.
add_executable(test_net_site_capturer site_capturer_main.cpp)
target_link_libraries(test_net_site_capturer PRIVATE avateer::net)
add_executable(test_net_site_renderer site_renderer_main.cpp)
target_link_libraries(test_net_site_renderer PRIVATE avateer::net)
set_target_properties(test_net_site_capturer test_net_site_renderer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
avateer_test(net_multihost LABELS net SOURCES multihost_test.cpp multihost_support.cpp LIBS avateer::net avateer::data_schema)
if(TARGET test_net_multihost)
  target_compile_definitions(test_net_multihost PRIVATE
    AVATEER_NATS_SERVER="${NATS_SERVER}"
    AVATEER_NET_CONFIGS="${PROJECT_SOURCE_DIR}/net/configs"
    AVATEER_TEST_PUBLISHER="$<TARGET_FILE:test_net_publisher>"
    AVATEER_SITE_CAPTURER="$<TARGET_FILE:test_net_site_capturer>"
    AVATEER_SITE_RENDERER="$<TARGET_FILE:test_net_site_renderer>")
  add_dependencies(test_net_multihost test_net_publisher test_net_site_capturer test_net_site_renderer)
endif()
