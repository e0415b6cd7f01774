#include "live_view.h"

#include <chrono>
#include <cmath>
#include <iostream>

namespace swarmtrack::cli {

void AddLiveViewOptions(CLI::App& app, LiveViewOptions* o, bool with_wait) {
  app.add_option("--foxglove", o->port,
                 "serve the run live over the Foxglove WebSocket protocol on PORT (0: any free port, printed); "
                 "in Foxglove: Open connection > Foxglove WebSocket > ws://127.0.0.1:PORT")
      ->check(CLI::Range(0, 65535).description("a TCP port in [0, 65535]"));
  app.add_option("--foxglove-address", o->address,
                 "address the live view binds to (default 127.0.0.1; 0.0.0.0 for every interface: anyone who "
                 "can reach it can watch)");
  app.add_option("--foxglove-queue", o->queue,
                 "messages queued per viewer before a viewer that reads too slowly loses messages (default 4096; "
                 "the run never waits for a viewer)")
      ->check(CLI::Range(1, 1000000));
  if (with_wait) {
    app.add_option("--foxglove-wait", o->wait_s,
                   "wait up to S seconds for a viewer to subscribe before the run starts (default 0: start at once)")
        ->check(CLI::Range(0.0, 86400.0));
  }
}

std::unique_ptr<live::FoxgloveServer> StartLiveView(const std::string& command, const LiveViewOptions& o) {
  live::ServerOptions so;
  so.address = o.address;
  so.port = o.port;
  so.name = "swarmtrack " + command;
  so.max_queued_messages = static_cast<std::size_t>(o.queue);
  so.log = [command](const std::string& line) {
    std::cerr << "swarmtrack " << command << ": live view: " << line << "\n";
  };
  auto server = std::make_unique<live::FoxgloveServer>();
  std::string why;
  if (!server->Start(so, &why)) {
    std::cerr << "swarmtrack " << command << ": --foxglove: cannot serve on " << why
              << (why.find("in use") != std::string::npos ? " (another process listens there: pick another port, or "
                                                            "0 for any free one)"
                                                          : "")
              << "\n";
    return nullptr;
  }
  std::cerr << "swarmtrack " << command << ": live view listening on " << server->url()
            << " (Foxglove: Open connection > Foxglove WebSocket)" << std::endl;
  return server;
}

void WaitForLiveViewer(const std::string& command, const LiveViewOptions& o, live::FoxgloveServer& server) {
  if (o.wait_s <= 0.0) return;
  std::cerr << "swarmtrack " << command << ": waiting up to " << o.wait_s << " s for a viewer to subscribe"
            << std::endl;
  const auto timeout = std::chrono::milliseconds(std::llround(o.wait_s * 1000.0));
  if (server.WaitForSubscriber(timeout))
    std::cerr << "swarmtrack " << command << ": a viewer subscribed: starting" << std::endl;
  else
    std::cerr << "swarmtrack " << command << ": no viewer after " << o.wait_s << " s: starting anyway" << std::endl;
}

}  // namespace swarmtrack::cli
