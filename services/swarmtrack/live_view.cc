#include "live_view.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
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
  so.flush_timeout_s = o.flush_timeout_s;
  so.log = [command](const std::string& line) {
    std::cerr << "swarmtrack " << command << ": live view: " << line << "\n";
  };
  auto server = std::make_unique<live::FoxgloveServer>();
  if (const core::Status started = server->Start(so); !started.ok()) {
    const std::string& why = started.error().message;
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

core::Status ProbeLiveViewPort(LiveViewOptions* o) {
  std::string why;  // set on failure
  const auto result = [&why](bool ok) { return ok ? core::Status::Ok() : core::Status(core::MakeError(why)); };
  const std::string where = o->address + ":" + std::to_string(o->port);
  sockaddr_in a4{};
  sockaddr_in6 a6{};
  sockaddr* addr = nullptr;
  socklen_t len = 0;
  int family = AF_INET;
  if (inet_pton(AF_INET, o->address.c_str(), &a4.sin_addr) == 1) {
    a4.sin_family = AF_INET;
    a4.sin_port = htons(static_cast<std::uint16_t>(o->port));
    addr = reinterpret_cast<sockaddr*>(&a4);
    len = sizeof a4;
  } else if (inet_pton(AF_INET6, o->address.c_str(), &a6.sin6_addr) == 1) {
    family = AF_INET6;
    a6.sin6_family = AF_INET6;
    a6.sin6_port = htons(static_cast<std::uint16_t>(o->port));
    addr = reinterpret_cast<sockaddr*>(&a6);
    len = sizeof a6;
  } else {
    why = "--foxglove-address: '" + o->address + "' is not an IPv4 or IPv6 address";
    return result(false);
  }
  const int fd = socket(family, SOCK_STREAM, 0);
  if (fd < 0) {
    why = std::string("socket: ") + std::strerror(errno);
    return result(false);
  }
  const int one = 1;
  (void)setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);  // as the server binds
  bool ok = bind(fd, addr, len) == 0 && listen(fd, 1) == 0;
  if (!ok) {
    why = "--foxglove: cannot serve on " + where + ": " + std::strerror(errno) +
          (errno == EADDRINUSE ? " (another process listens there: pick another port, or 0 for any free one)" : "");
  } else if (o->port == 0) {
    sockaddr_storage got{};
    socklen_t got_len = sizeof got;
    ok = getsockname(fd, reinterpret_cast<sockaddr*>(&got), &got_len) == 0;
    if (ok) {
      o->port = ntohs(family == AF_INET ? reinterpret_cast<sockaddr_in*>(&got)->sin_port
                                        : reinterpret_cast<sockaddr_in6*>(&got)->sin6_port);
    } else {
      why = std::string("getsockname: ") + std::strerror(errno);
    }
  }
  close(fd);
  return result(ok);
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
