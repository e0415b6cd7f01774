# Protobuf messages for recordings (MCAP) and viewers (Foxglove): mirrors of every IDL message
# (swarmtrack/msg/*.proto, one per idl/swarmtrack/msg/*.idl, kept in step by
# recording_proto_mirror_test), Foxglove's own schemas (foxglove/*.proto, from Foxglove's published
# schema documentation) and our plot series (swarmtrack/viz). Generated C++ at build time with
# protobuf_generate (protobuf 3.21, Debian).
find_package(Protobuf 3.21 REQUIRED)
file(GLOB SWARMTRACK_PROTO_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/swarmtrack/msg/*.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/swarmtrack/viz/*.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/*.proto)
add_library(swarmtrack_proto STATIC ${SWARMTRACK_PROTO_FILES})
protobuf_generate(TARGET swarmtrack_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_include_directories(swarmtrack_proto SYSTEM PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/gen>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(swarmtrack_proto PUBLIC protobuf::libprotobuf)
# Generated code is not ours: no strict warnings.
target_compile_options(swarmtrack_proto PRIVATE -w)
set_target_properties(swarmtrack_proto PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME proto)
add_library(swarmtrack::proto ALIAS swarmtrack_proto)
install(TARGETS swarmtrack_proto EXPORT swarmtrackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/gen/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.pb.h")
