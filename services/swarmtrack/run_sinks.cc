#include "run_sinks.h"

#include <iostream>
#include <vector>

namespace swarmtrack::cli {

void AddRunSinkOptions(CLI::App& app, RunSinkOptions* o, const std::string& record_help, const std::string& pace_help) {
  app.add_option("--record", o->record_path, record_help);
  app.add_option("--record-compression", o->record_compression, "chunk compression of --record: zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  AddLiveViewOptions(app, &o->live_view, /*with_wait=*/true);
  app.add_option("--pace", o->pace, pace_help)->check(CLI::Range(0.0, 1e6));
}

bool OpenRunSinks(const std::string& command, const RunSinkOptions& options, RunSinks* out) {
  std::vector<recording::MessageSink*> sinks;
  if (!options.record_path.empty()) {
    recording::WriterOptions wo;
    recording::ParseCompression(options.record_compression, &wo.compression);
    out->file = std::make_unique<recording::McapWriter>();
    if (const core::Status opened = out->file->Open(options.record_path, wo); !opened.ok()) {
      std::cerr << "swarmtrack " << command << ": --record: " << opened.error().message << "\n";
      return false;
    }
    sinks.push_back(out->file.get());
  }
  if (options.live_view.enabled()) {
    out->server = StartLiveView(command, options.live_view);
    if (!out->server) return false;
    sinks.push_back(out->server.get());
  }
  if (sinks.empty()) {
    std::cerr << "swarmtrack " << command << ": neither --record nor --foxglove\n";
    return false;
  }
  out->sink = sinks.front();
  if (sinks.size() > 1) {
    out->tee = std::make_unique<recording::TeeSink>(sinks);
    out->sink = out->tee.get();
  }
  return true;
}

void PrintLiveViewStats(std::ostream& out, const live::FoxgloveServer& server) {
  const live::ServerStats st = server.stats();
  out << "live view           " << st.messages_sent << " messages to " << st.clients_connected << " clients ("
      << st.messages_dropped << " dropped to slow clients) of " << st.messages_in << " produced\n";
}

}  // namespace swarmtrack::cli
