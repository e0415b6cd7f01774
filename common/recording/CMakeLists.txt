# MCAP recording (writer and reader from the public spec), no DDS: zstd and lz4 chunk compression.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
swarmtrack_add_library(NAME recording
  SOURCES src/mcap.cc src/sink.cc
  DEPS swarmtrack::core
  PRIVATE_DEPS PkgConfig::ZSTD PkgConfig::LZ4)

# Runs as MCAP files with Protobuf messages that Foxglove opens: wire messages, 3D scene, plots,
# log lines; and the run report computed back from such a file.
swarmtrack_add_library(NAME run_recording
  SOURCES src/protobuf_schema.cc src/wire_proto.cc src/run_recorder.cc src/run_report.cc
  DEPS swarmtrack::recording swarmtrack::proto swarmtrack::sim swarmtrack::scenario nlohmann_json::nlohmann_json)

# Videography flights (third paper) as MCAP files: the wire messages, the 3D scene with camera
# frusta, plots, log lines; and the flight report computed back from such a file.
swarmtrack_add_library(NAME videography_recording
  SOURCES src/videography_proto.cc src/videography_recorder.cc
  DEPS swarmtrack::recording swarmtrack::run_recording swarmtrack::proto swarmtrack::videography_wire
       swarmtrack::videography_scenario nlohmann_json::nlohmann_json)
