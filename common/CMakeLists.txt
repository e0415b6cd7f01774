# Pure libraries, one folder per component: math depends on Eigen (and Ceres / NLopt where a
# solver is needed), never on DDS. Order matters: a component comes after what it uses.
foreach(component core radio protocol target sensing estimation control scenario sim report chameleon videography transport recording live)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
