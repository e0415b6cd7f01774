if(NOT (SWARMTRACK_WITH_DDS AND EXISTS ${PROJECT_SOURCE_DIR}/idl/CMakeLists.txt))
  return()
endif()

# DDS Security: identities, permissions and attackers on every vendor pair (label security; and
# sanitize_dds: ~25-40 s under ASan, with deploy/lsan.supp for Fast DDS's leak on a refused participant).
find_package(OpenSSL REQUIRED)
add_executable(security_attacker attacker.cc)
target_link_libraries(security_attacker PRIVATE swarmtrack::transport)
swarmtrack_target_defaults(security_attacker)
swarmtrack_add_test(NAME security_test
  SOURCES security_test.cc
  DEPS swarmtrack::transport OpenSSL::Crypto
  LABELS security integration sanitize_dds TIMEOUT 900)
target_compile_definitions(security_test PRIVATE SWARMTRACK_ATTACKER_PATH="$<TARGET_FILE:security_attacker>")
add_dependencies(security_test swarmtrack security_attacker)  # bin/swarmtrack-security-init is copied with swarmtrack
# Under ASan: full malloc stacks (the slow unwinder), else a leak inside Fast DDS's handshake stops at
# libcrypto (no frame pointers) and deploy/lsan.supp's Fast DDS frame cannot match it. Appended to
# the stage's LSAN_OPTIONS as ":fast_unwind_on_malloc=0"; no effect without LeakSanitizer.
set_tests_properties(security_test PROPERTIES ENVIRONMENT_MODIFICATION "LSAN_OPTIONS=string_append::fast_unwind_on_malloc=0")

# What the wire shows across two network namespaces (labels security, network; root, else skipped):
# the marker written in the clear is in a capture, never when secured.
add_executable(wire_capture wire_capture.cc)
swarmtrack_target_defaults(wire_capture)
swarmtrack_add_test(NAME security_wire_test
  SOURCES wire_test.cc
  DEPS swarmtrack::transport
  LABELS security network sanitize_dds TIMEOUT 600)
target_compile_definitions(security_wire_test PRIVATE SWARMTRACK_ATTACKER_PATH="$<TARGET_FILE:security_attacker>"
  SWARMTRACK_WIRE_CAPTURE_PATH="$<TARGET_FILE:wire_capture>")
add_dependencies(security_wire_test swarmtrack security_attacker wire_capture)
