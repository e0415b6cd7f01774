# Every executable in the build's bin/ (the installed ones, the benchmarks and the test tools)
# answers --help (exit 0, nothing written) and rejects an unknown option (exit 2).
swarmtrack_add_test(NAME cli_help_test SOURCES help_test.cc LABELS integration TIMEOUT 300)
# Built after everything else that lands in bin/, so that the listing is complete; deferred to the
# end of the top-level CMakeLists.txt, after benchmarks/ defined its targets.
function(swarmtrack_cli_help_test_dependencies)
  foreach(t swarmtrack swarmtrack-world swarmtrack-sensing swarmtrack-estimator swarmtrack-control
            swarmtrack-chameleon-sensing swarmtrack-chameleon-control swarmtrack-discovery tracking_benchmarks
            chameleon_bench chameleon_experiments swarmtrack_services_bench swarmtrack_dds_latency
            swarmtrack_fastdds_raw swarmtrack_cyclone_raw swarmtrack_transport_probe swarmtrack_hostile_writer)
    if(TARGET ${t})
      add_dependencies(cli_help_test ${t})
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL swarmtrack_cli_help_test_dependencies)
