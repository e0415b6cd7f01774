# Tests by kind: unit (in-process, pure libraries), integration (processes over DDS), fault
# (network namespaces, loss, crashes). Each kind has one folder per component. tests/support is
# the library they share (and the main() that makes a skipped test show as skipped); tests/fault
# registers its tests itself and has its own helpers still: migrating it to swarmtrack_add_test
# and swarmtrack::test_support is left to its owner.
add_subdirectory(support)
foreach(kind unit integration fault security)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${kind})
    file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${kind}
         ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*)
    foreach(child IN LISTS children)
      if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/${child}/CMakeLists.txt)
        add_subdirectory(${kind}/${child})
      endif()
    endforeach()
  endif()
endforeach()
