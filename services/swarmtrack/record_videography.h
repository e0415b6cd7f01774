#pragma once
/// `swarmtrack record` of a videography flight (a scenario with `shots`): see record_videography.cc.

#include <string>
#include <vector>

#include "swarmtrack/live/foxglove_server.h"
#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::cli {

/// What RunRecord parsed, for a videography scenario.
struct VideographyRecordArgs {
  std::string out_path;  ///< "" with a live view only
  std::string scenario_path;
  std::vector<std::string> sets;
  std::string command = "record";  ///< what /run_info names as the source
  std::string stats_path;
  int trial = 0;            ///< the world's --trial
  double duration_s = 0.0;  ///< the world's --duration, s (0: the whole lap)
  double ready_timeout_s = 120.0;
  double viewer_wait_s = 0.0;  ///< --foxglove-wait, s
  transport::Vendor vendor = transport::Vendor::kFastDds;
  transport::TransportOptions transport;  ///< domain, prefix, discovery, security
  recording::WriterOptions writer;
  live::FoxgloveServer* server = nullptr;  ///< the live view, or null
};

int RunRecordVideography(const VideographyRecordArgs& args);

}  // namespace swarmtrack::cli
