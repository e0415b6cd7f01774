#pragma once
/// Where `simulate` (bearing-only and videography) writes its first run's messages: the --record
/// MCAP file, the --foxglove live view, or both through one tee, so the live view advertises
/// exactly the channels and schemas of the file.

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <memory>
#include <string>

#include "live_view.h"
#include "swarmtrack/live/foxglove_server.h"
#include "swarmtrack/recording/mcap.h"
#include "swarmtrack/recording/sink.h"

namespace swarmtrack::cli {

/// The options that ask for them: --record FILE, --record-compression, the live view's and --pace.
struct RunSinkOptions {
  std::string record_path;                  ///< --record FILE ("" none)
  std::string record_compression = "zstd";  ///< --record-compression
  LiveViewOptions live_view;                ///< --foxglove ...
  double pace = -1.0;                       ///< --pace X (< 0: not given; see Pace())
  /// A recording, a live view or both asked for.
  bool any() const { return !record_path.empty() || live_view.enabled(); }
  /// --pace, by default 1 (real time) with a live view, else 0 (as fast as it computes).
  double Pace() const { return pace >= 0.0 ? pace : live_view.enabled() ? 1.0 : 0.0; }
};

/// Adds --record (described by `record_help`), --record-compression, the live view's options
/// (with --foxglove-wait) and --pace (`pace_help`) to `app`.
void AddRunSinkOptions(CLI::App& app, RunSinkOptions* options, const std::string& record_help,
                       const std::string& pace_help);

struct RunSinks {
  std::unique_ptr<recording::McapWriter> file;   ///< with --record
  std::unique_ptr<live::FoxgloveServer> server;  ///< with --foxglove
  std::unique_ptr<recording::TeeSink> tee;       ///< with both
  recording::MessageSink* sink = nullptr;        ///< what the run's recorder writes to
};

/// Opens the --record file and the live view that `options` ask for (options.any()). False with
/// the reason on standard error ("swarmtrack CMD: --record: ...", or StartLiveView's).
bool OpenRunSinks(const std::string& command, const RunSinkOptions& options, RunSinks* out);

/// The "live view ..." line of a run's summary: what the server sent, to how many, what it dropped.
void PrintLiveViewStats(std::ostream& out, const live::FoxgloveServer& server);

}  // namespace swarmtrack::cli
