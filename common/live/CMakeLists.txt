# Live view: the Foxglove WebSocket protocol server (websocketpp on standalone asio), a
# recording::MessageSink. Network I/O, no DDS, no math.
find_package(Threads REQUIRED)
swarmtrack_add_library(NAME live
  SOURCES src/foxglove_server.cc
  DEPS swarmtrack::recording
  PRIVATE_DEPS swarmtrack::core nlohmann_json::nlohmann_json Threads::Threads)
# websocketpp 0.8.2 (Debian 12) does not compile as C++20 (template-ids on constructors, an error
# in GCC 12); its only user is this file, behind a C++17-clean header.
set_target_properties(swarmtrack_live PROPERTIES CXX_STANDARD 17)
