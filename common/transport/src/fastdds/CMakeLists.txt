# Fast DDS backend: the types fastddsgen generates from idl/ (C++, <swarmtrack/msg/X.h> and
# <swarmtrack/msg/XPubSubTypes.h>), the participant, the discovery server.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

# Both generators write X.h: this vendor's tree is its own (a translation unit sees only one).
set(fastdds_root ${CMAKE_CURRENT_BINARY_DIR}/idl)
set(fastdds_out ${fastdds_root}/swarmtrack/msg)
set(fastdds_sources)
foreach(name IN LISTS SWARMTRACK_IDL_NAMES)
  set(idl ${SWARMTRACK_IDL_DIR}/swarmtrack/msg/${name}.idl)
  set(outputs ${fastdds_out}/${name}.h ${fastdds_out}/${name}.cxx
              ${fastdds_out}/${name}PubSubTypes.h ${fastdds_out}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${fastdds_out}
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -I ${SWARMTRACK_IDL_DIR} -d ${fastdds_out} ${idl}
    DEPENDS ${SWARMTRACK_IDL_FILES}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  list(APPEND fastdds_sources ${fastdds_out}/${name}.cxx ${fastdds_out}/${name}PubSubTypes.cxx)
endforeach()

# Generated code is not ours: SYSTEM includes, no strict warnings (and its own noise silenced).
add_library(swarmtrack_idl_fastdds STATIC ${fastdds_sources})
target_include_directories(swarmtrack_idl_fastdds SYSTEM PUBLIC $<BUILD_INTERFACE:${fastdds_root}>)
target_link_libraries(swarmtrack_idl_fastdds PUBLIC fastrtps fastcdr)
target_compile_options(swarmtrack_idl_fastdds PRIVATE -w)
set_target_properties(swarmtrack_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME idl_fastdds)
add_library(swarmtrack::idl_fastdds ALIAS swarmtrack_idl_fastdds)
install(TARGETS swarmtrack_idl_fastdds EXPORT swarmtrackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

swarmtrack_transport_backend(NAME FastDds
  SOURCES convert.cc fastdds_transport.cc registration.cc
  LINK swarmtrack_idl_fastdds)
