# IDL messages of swarmtrack, generated at build time for both DDS vendors from the same files.
#
#   swarmtrack::idl_fastdds  fastddsgen (C++), headers <swarmtrack/msg/X.h>, <swarmtrack/msg/XPubSubTypes.h>
#   swarmtrack::idl_cyclone  Cyclone idlc (C99, compiled as C), headers <swarmtrack/msg/X.h>
#
# Both write X.h, so the outputs live in separate trees (build/idl/fastdds, build/idl/cyclone) and a
# translation unit must use only one of the two libraries. Generated code is not ours: its include
# directories are SYSTEM and swarmtrack_target_defaults (strict warnings, -Werror) is not applied.
# Interop rules (see shared/notes/platform-facts.md): every struct is @final (XCDR1), type names are
# "swarmtrack::msg::T" on both sides, and fastddsgen runs without -typeobject.

set(SWARMTRACK_IDL_NAMES Header Vehicle Estimation System Videography)
set(SWARMTRACK_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(SWARMTRACK_IDL_FILES)
foreach(name IN LISTS SWARMTRACK_IDL_NAMES)
  list(APPEND SWARMTRACK_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/swarmtrack/msg/${name}.idl)
endforeach()

# The IDL itself, installed with the library: a program of another vendor or language generates
# its own types from it to join a running swarm (same type names, @final: XCDR1).
install(FILES ${SWARMTRACK_IDL_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/swarmtrack/idl/swarmtrack/msg)

# ---- Fast DDS (fastddsgen, C++) ---------------------------------------------------------------
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

set(fastdds_root ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
set(fastdds_out ${fastdds_root}/swarmtrack/msg)
set(fastdds_sources)
foreach(name IN LISTS SWARMTRACK_IDL_NAMES)
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/swarmtrack/msg/${name}.idl)
  set(outputs ${fastdds_out}/${name}.h ${fastdds_out}/${name}.cxx
              ${fastdds_out}/${name}PubSubTypes.h ${fastdds_out}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${fastdds_out}
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -I ${CMAKE_CURRENT_SOURCE_DIR} -d ${fastdds_out} ${idl}
    DEPENDS ${SWARMTRACK_IDL_FILES}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  list(APPEND fastdds_sources ${fastdds_out}/${name}.cxx ${fastdds_out}/${name}PubSubTypes.cxx)
endforeach()

add_library(swarmtrack_idl_fastdds STATIC ${fastdds_sources})
target_include_directories(swarmtrack_idl_fastdds SYSTEM PUBLIC $<BUILD_INTERFACE:${fastdds_root}>)
target_link_libraries(swarmtrack_idl_fastdds PUBLIC fastrtps fastcdr)
# Generated code: no strict warnings of ours, and silence its own noise.
target_compile_options(swarmtrack_idl_fastdds PRIVATE -w)
set_target_properties(swarmtrack_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON
  EXPORT_NAME idl_fastdds)
add_library(swarmtrack::idl_fastdds ALIAS swarmtrack_idl_fastdds)
install(TARGETS swarmtrack_idl_fastdds EXPORT swarmtrackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# ---- Cyclone DDS (idlc, C) in its own binary dir ------------------------------------------------
add_subdirectory(cyclone)
