# Cyclone DDS backend: the C types idlc generates from idl/, the participant (C API; Debian has no
# Cyclone C++ binding). Its XML configuration (config_xml.cc) is plain text and built with the
# transport library itself, so builds without DDS can print and test it.
find_package(CycloneDDS REQUIRED)

# idlc_generate writes into this directory's binary dir (apart from fastddsgen's output); BASE_DIR
# keeps the swarmtrack/msg/ layout so that the generated `#include "swarmtrack/msg/Header.h"` resolves.
idlc_generate(TARGET swarmtrack_idl_cyclone_gen
  FILES ${SWARMTRACK_IDL_FILES}
  BASE_DIR ${SWARMTRACK_IDL_DIR}
  INCLUDES ${SWARMTRACK_IDL_DIR}
  DEFAULT_EXTENSIBILITY final)

# Take the generated sources (not a link to the INTERFACE target, which is not exportable).
get_target_property(cyclone_gen_sources swarmtrack_idl_cyclone_gen INTERFACE_SOURCES)
add_library(swarmtrack_idl_cyclone STATIC ${cyclone_gen_sources})
add_dependencies(swarmtrack_idl_cyclone swarmtrack_idl_cyclone_gen_generate)
target_include_directories(swarmtrack_idl_cyclone SYSTEM PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
target_link_libraries(swarmtrack_idl_cyclone PUBLIC CycloneDDS::ddsc)
target_compile_options(swarmtrack_idl_cyclone PRIVATE -w)
set_target_properties(swarmtrack_idl_cyclone PROPERTIES POSITION_INDEPENDENT_CODE ON
  LINKER_LANGUAGE C EXPORT_NAME idl_cyclone)
add_library(swarmtrack::idl_cyclone ALIAS swarmtrack_idl_cyclone)
install(TARGETS swarmtrack_idl_cyclone EXPORT swarmtrackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

swarmtrack_transport_backend(NAME CycloneDds
  SOURCES convert.cc cyclone_transport.cc registration.cc
  LINK swarmtrack_idl_cyclone)
