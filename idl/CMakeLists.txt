# IDL messages of swarmtrack: the one source of both vendors' types. Each vendor's backend folder
# generates its own types from these files (common/transport/src/fastdds: fastddsgen, C++;
# common/transport/src/cyclone: idlc, C). Interop rules (see shared/notes/platform-facts.md): every
# struct is @final (XCDR1), type names are "swarmtrack::msg::T" on both sides, and fastddsgen runs
# without -typeobject.

set(SWARMTRACK_IDL_NAMES Header Vehicle Estimation System Videography CACHE INTERNAL "IDL files (swarmtrack/msg/NAME.idl)")
set(SWARMTRACK_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "include root of the IDL files")
set(idl_files)
foreach(name IN LISTS SWARMTRACK_IDL_NAMES)
  list(APPEND idl_files ${CMAKE_CURRENT_SOURCE_DIR}/swarmtrack/msg/${name}.idl)
endforeach()
set(SWARMTRACK_IDL_FILES ${idl_files} CACHE INTERNAL "the IDL files, full paths")

# The IDL itself, installed with the library: a program of another vendor or language generates
# its own types from it to join a running swarm (same type names, @final: XCDR1).
install(FILES ${SWARMTRACK_IDL_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/swarmtrack/idl/swarmtrack/msg)
