// swarmtrack-discovery: the Fast DDS discovery server of a swarm that runs with
// `--discovery server` (see transport::Discovery::kServer; `swarmtrack launch` starts one by itself
// for large Fast DDS swarms). It only relays discovery: data goes straight between the vehicles'
// processes, and matched endpoints keep working if it stops.
//
//   swarmtrack-discovery --listen A.B.C.D:PORT [--domain D]
//
// Prints the participants it knows when that changes (at most every 5 s); stops on SIGINT/SIGTERM.

#include <signal.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <ctime>
#include <iostream>

#include "swarmtrack/transport/transport.h"

int main(int argc, char** argv) {
  namespace st = swarmtrack::transport;
  CLI::App app{"swarmtrack-discovery: Fast DDS discovery server of a swarm", "swarmtrack-discovery"};
  st::TransportOptions o;
  o.name = "swarmtrack-discovery";
  int domain = 0;
  app.add_option("--listen", o.discovery_server, "UDPv4 address to serve on, A.B.C.D:PORT")->required();
  app.add_option("--domain", domain, "DDS domain id (0..232)")->check(CLI::Range(0, 232));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  o.domain_id = static_cast<std::uint32_t>(domain);
  if (const auto address = st::ParseUdpAddress(o.discovery_server); !address) {
    std::cerr << "swarmtrack-discovery: --listen: " << address.error().message << "\n";
    return 2;
  }
  // Signals are taken synchronously (sigtimedwait) so the wait below is also the stop check.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);  // before any DDS thread starts: they inherit it
  auto server = st::MakeDiscoveryServer(o);
  if (!server.ok()) {
    std::cerr << "swarmtrack-discovery: " << server.error().ToString() << "\n";
    return 1;
  }
  std::cerr << "swarmtrack-discovery: serving domain " << domain << " on " << (*server)->address() << "\n";
  std::size_t reported = 0;
  for (;;) {
    const timespec period{5, 0};
    const int sig = sigtimedwait(&stop, nullptr, &period);
    if (sig == SIGINT || sig == SIGTERM) break;
    if (sig < 0 && errno != EAGAIN && errno != EINTR) {
      std::cerr << "swarmtrack-discovery: sigtimedwait failed (errno " << errno << ")\n";
      return 1;
    }
    const std::size_t n = (*server)->participants();
    if (n != reported) {
      std::cerr << "swarmtrack-discovery: " << n << " participants\n";
      reported = n;
    }
  }
  std::cerr << "swarmtrack-discovery: stopping with " << (*server)->participants() << " participants\n";
  return 0;
}
