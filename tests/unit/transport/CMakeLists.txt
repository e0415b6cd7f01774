# sanitize_thread: deploy/test.sh's TSan stage runs these (the readers' pump threads).
swarmtrack_add_test(NAME transport_inprocess_test
  SOURCES inprocess_test.cc
  DEPS swarmtrack::transport
  LABELS unit sanitize_thread TIMEOUT 60)

if(TARGET swarmtrack_transport_fastdds_obj OR (SWARMTRACK_WITH_DDS AND EXISTS ${PROJECT_SOURCE_DIR}/idl/CMakeLists.txt))
  # The conversions are internal to the transport (src/): the tests include them directly and
  # link the transport (which contains them) plus one vendor's generated types for the headers.
  swarmtrack_add_test(NAME transport_convert_fastdds_test
    SOURCES convert_fastdds_test.cc
    DEPS swarmtrack::transport swarmtrack_idl_fastdds
    LABELS unit TIMEOUT 60)
  target_include_directories(transport_convert_fastdds_test PRIVATE
    ${PROJECT_SOURCE_DIR}/common/transport/src)
  swarmtrack_add_test(NAME transport_convert_cyclone_test
    SOURCES convert_cyclone_test.cc
    DEPS swarmtrack::transport swarmtrack_idl_cyclone
    LABELS unit TIMEOUT 60)
  target_include_directories(transport_convert_cyclone_test PRIVATE
    ${PROJECT_SOURCE_DIR}/common/transport/src)
endif()

swarmtrack_add_test(NAME transport_reader_delay_test
  SOURCES reader_delay_test.cc
  DEPS swarmtrack::transport
  LABELS unit sanitize_thread TIMEOUT 60)
