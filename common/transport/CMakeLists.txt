# Vendor-neutral transport (transport.h) with three backends: in-process (always), Fast DDS and
# Cyclone DDS (when SWARMTRACK_WITH_DDS). The vendor sources are object libraries so that each sees
# only its own generated headers (both generators write swarmtrack/msg/X.h); vendor libraries are
# private link dependencies: no vendor header is reachable from include/.
#
# idl/ is added after common/, so the idl targets are referenced by name here and resolved at
# generate time.

set(transport_dds OFF)
if(SWARMTRACK_WITH_DDS AND EXISTS ${PROJECT_SOURCE_DIR}/idl/CMakeLists.txt)
  set(transport_dds ON)
endif()

set(transport_deps swarmtrack::core swarmtrack::radio)
if(TARGET swarmtrack::protocol)
  list(APPEND transport_deps swarmtrack::protocol)
endif()

set(transport_objects)
if(transport_dds)
  find_package(fastrtps REQUIRED)
  find_package(CycloneDDS REQUIRED)

  add_library(swarmtrack_transport_fastdds_obj OBJECT
    src/fastdds/convert.cc src/fastdds/fastdds_transport.cc)
  target_link_libraries(swarmtrack_transport_fastdds_obj PRIVATE swarmtrack_idl_fastdds ${transport_deps})
  target_compile_definitions(swarmtrack_transport_fastdds_obj PRIVATE SWARMTRACK_TRANSPORT_HAS_FASTDDS)

  add_library(swarmtrack_transport_cyclone_obj OBJECT
    src/cyclone/convert.cc src/cyclone/cyclone_transport.cc)
  target_link_libraries(swarmtrack_transport_cyclone_obj PRIVATE swarmtrack_idl_cyclone ${transport_deps})
  target_compile_definitions(swarmtrack_transport_cyclone_obj PRIVATE SWARMTRACK_TRANSPORT_HAS_CYCLONEDDS)

  foreach(obj swarmtrack_transport_fastdds_obj swarmtrack_transport_cyclone_obj)
    target_include_directories(${obj} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    set_target_properties(${obj} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    swarmtrack_target_defaults(${obj})
    list(APPEND transport_objects $<TARGET_OBJECTS:${obj}>)
  endforeach()
endif()

find_package(OpenSSL REQUIRED)  # DDS Security: checks of certificates and signed documents (security.cc)
swarmtrack_add_library(NAME transport
  SOURCES src/transport.cc src/inprocess.cc src/security.cc ${transport_objects}
  DEPS ${transport_deps})
if(NOT TARGET swarmtrack::protocol)
  # protocol not buildable yet: its header is all the transport needs to compile.
  target_include_directories(swarmtrack_transport PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/common/protocol/include>)
endif()
target_link_libraries(swarmtrack_transport PRIVATE Threads::Threads OpenSSL::Crypto)
if(transport_dds)
  target_compile_definitions(swarmtrack_transport PRIVATE
    SWARMTRACK_TRANSPORT_HAS_FASTDDS SWARMTRACK_TRANSPORT_HAS_CYCLONEDDS)
  target_link_libraries(swarmtrack_transport PRIVATE
    $<LINK_ONLY:swarmtrack_idl_fastdds> $<LINK_ONLY:swarmtrack_idl_cyclone>)
endif()
