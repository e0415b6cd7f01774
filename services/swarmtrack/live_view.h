#pragma once
/// `--foxglove PORT` / `--foxglove-address A` of the commands that serve a run live
/// (simulate, record, launch): the options and starting the server with clear errors.

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "swarmtrack/live/foxglove_server.h"

namespace swarmtrack::cli {

struct LiveViewOptions {
  int port = -1;                      ///< -1: no live view
  std::string address = "127.0.0.1";  ///< loopback unless asked: the protocol has no authentication
  double wait_s = 0.0;                ///< wait this long for a client's first subscription, s
  int queue = 4096;                   ///< per-client queue, messages (a slower reader loses the excess)
  double flush_timeout_s = 3.0;       ///< at the end, how long queued frames may still go out, s
  bool enabled() const { return port >= 0; }
};

/// Adds --foxglove, --foxglove-address, --foxglove-queue and (with `with_wait`) --foxglove-wait to `app`.
void AddLiveViewOptions(CLI::App& app, LiveViewOptions* options, bool with_wait);

/// Starts the server and prints "CMD: live view on ws://A:P ..." to standard error (the line a
/// script or test waits for). Null with a message on standard error ("port in use", ...).
std::unique_ptr<live::FoxgloveServer> StartLiveView(const std::string& command, const LiveViewOptions& options);

/// For a live view served by another process (launch -> record): checks that ADDRESS:PORT can be
/// bound now (port 0: asks the kernel for a free port and sets `options->port` to it), so a port in
/// use is reported before the run starts. An error (source "", the message naming the option).
core::Status ProbeLiveViewPort(LiveViewOptions* options);

/// With --foxglove-wait: blocks until a client subscribed (or the wait ran out), saying so.
void WaitForLiveViewer(const std::string& command, const LiveViewOptions& options, live::FoxgloveServer& server);

}  // namespace swarmtrack::cli
