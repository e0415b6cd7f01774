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
# Under TSan, asio's handler calls use no fence (ASIO_DISABLE_FENCED_BLOCK): TSan does not model
# std::atomic_thread_fence (GCC 12 warns, -Werror=tsan), and asio's scheduler hands each handler
# over under its mutex, which TSan does see (the fence orders nothing TSan could check).
if(SWARMTRACK_SANITIZE STREQUAL "thread")
  target_compile_definitions(swarmtrack_live PRIVATE ASIO_DISABLE_FENCED_BLOCK)
endif()
