# Output of runs: tables, JSON, plots (gnuplot) and progress. Not math: may do I/O.
swarmtrack_add_library(NAME report
  SOURCES src/report.cc src/plots.cc src/progress.cc
  DEPS swarmtrack::sim nlohmann_json::nlohmann_json)
