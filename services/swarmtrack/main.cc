// swarmtrack: command-line entry point. Sub-commands live in *_command.cc.

#include <cstring>
#include <iostream>

#include "commands.h"

namespace {
void Usage(std::ostream& out) {
  out << "usage: swarmtrack <command> [options]\n\n"
         "commands:\n"
         "  simulate SCENARIO   run a scenario in one process (in-process radio), Monte-Carlo runs\n"
         "  position            solve one multi-camera positioning instance (flying chameleons)\n"
         "  plan-shots SCENARIO assign videography shots to drones (heuristic + ILP, Ray et al. 2021)\n"
         "  report FILE.mcap    the run report recomputed from a recording (simulate --record)\n"
         "  launch SCENARIO     run a scenario as DDS processes on localhost (needs a DDS build)\n"
         "  vehicle SCENARIO    one vehicle's processes on this host, supervised (--id N)\n"
         "  world SCENARIO      the world alone on this host, supervised\n"
         "  netlab SCENARIO     a swarm with every vehicle in its own network namespace, network faults (root)\n"
         "  compose SCENARIO    print a docker-compose file of a swarm (--vehicles N)\n"
         "  security init DIR   make DDS Security material (CA, identities, permissions) for a swarm\n"
         "  security revoke DIR revoke an identity (--identity NAME) in the CA's revocation list\n"
         "  record OUT.mcap     record every topic of a running swarm (--domain D --prefix P)\n"
         "  replay FILE.mcap    publish a recording back on DDS (--lockstep: the world of fresh processes)\n\n"
         "Run 'swarmtrack <command> --help' for a command's options.\n";
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    Usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  if (command == "simulate") return swarmtrack::cli::RunSimulate(argc - 1, argv + 1);
  if (command == "report") return swarmtrack::cli::RunReport(argc - 1, argv + 1);
  if (command == "position") return swarmtrack::cli::RunPosition(argc - 1, argv + 1);
  if (command == "plan-shots") return swarmtrack::cli::RunPlanShots(argc - 1, argv + 1);
#ifdef SWARMTRACK_HAVE_LAUNCH
  if (command == "launch") return swarmtrack::cli::RunLaunch(argc - 1, argv + 1);
  if (command == "vehicle") return swarmtrack::cli::RunVehicle(argc - 1, argv + 1);
  if (command == "world") return swarmtrack::cli::RunWorld(argc - 1, argv + 1);
  if (command == "netlab") return swarmtrack::cli::RunNetlab(argc - 1, argv + 1);
  if (command == "compose") return swarmtrack::cli::RunCompose(argc - 1, argv + 1);
  if (command == "security") return swarmtrack::cli::RunSecurity(argc - 1, argv + 1);
  if (command == "record") return swarmtrack::cli::RunRecord(argc - 1, argv + 1);
  if (command == "replay") return swarmtrack::cli::RunReplay(argc - 1, argv + 1);
#endif
  std::cerr << "swarmtrack: unknown command '" << command << "'\n";
  Usage(std::cerr);
  return 2;
}
