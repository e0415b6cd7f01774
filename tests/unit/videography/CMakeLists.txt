foreach(name ellipsoid shot target_model heuristic)
  swarmtrack_add_test(NAME videography_${name}_test SOURCES ${name}_test.cc
    DEPS swarmtrack::videography LABELS unit)
endforeach()

# The LP export is read back with CBC's own LP reader.
swarmtrack_add_test(NAME videography_assignment_test SOURCES assignment_test.cc
  DEPS swarmtrack::videography PkgConfig::CBC LABELS unit)
