# net: channels over NATS — subject naming, a private nats-server, and the client (publish,
# subscribe, request/reply) over libnats. libnats is included from net/src only.
avateer_module(net
  SOURCES
    src/channel.cpp
    src/socket_util.cpp
    src/server.cpp
    src/nats_util.cpp
    src/subscription.cpp
    src/client.cpp
    src/nkey_login.cpp
    src/client_typed.cpp
    src/recording.cpp
    src/presence.cpp
    src/assets.cpp
    src/stream_stats.cpp
    src/shared_server.cpp
    src/security.cpp
  PUBLIC_DEPS avateer::data_schema
  PRIVATE_DEPS PkgConfig::NATS)
