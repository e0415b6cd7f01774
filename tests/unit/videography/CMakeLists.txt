foreach(name ellipsoid shot target_model heuristic)
  swarmtrack_add_test(NAME videography_${name}_test SOURCES ${name}_test.cc
    DEPS swarmtrack::videography LABELS unit)
endforeach()
