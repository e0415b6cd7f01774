#pragma once
/// Sub-commands of the `swarmtrack` command-line tool. Each takes the arguments after its name
/// (argv[0] is the sub-command name) and returns the process exit status.

#include "swarmtrack/core/clock.h"

namespace swarmtrack::cli {

/// The commands' clock (the host's steady clock): paces, timelines and solve times read it.
inline core::Clock& CliClock() { return core::SteadyClock::Instance(); }

int RunSimulate(int argc, char** argv);  ///< swarmtrack simulate (in-process simulator)
int RunPosition(int argc, char** argv);  ///< swarmtrack position (multi-camera positioning)
int RunLaunch(int argc, char** argv);    ///< swarmtrack launch (DDS services on localhost)
int RunReport(int argc, char** argv);    ///< swarmtrack report (run report from a recording)
int RunPlanShots(int argc, char** argv);
int RunSimulateVideography(int argc, char** argv);  ///< swarmtrack simulate on a videography scenario  ///< swarmtrack plan-shots (videography shot assignment)
int RunVehicle(int argc, char** argv);   ///< swarmtrack vehicle (one vehicle's processes, supervised)
int RunWorld(int argc, char** argv);     ///< swarmtrack world (the world alone, supervised)
int RunNetlab(int argc, char** argv);    ///< swarmtrack netlab (a swarm in network namespaces, faults)
int RunCompose(int argc, char** argv);   ///< swarmtrack compose (prints a docker-compose file)
int RunSecurity(int argc, char** argv);
int RunReplay(int argc, char** argv);    ///< swarmtrack replay (a recording back on DDS)
int RunRecord(int argc, char** argv);    ///< swarmtrack record (a swarm's topics into an MCAP file)  ///< swarmtrack security init (DDS Security material)

}  // namespace swarmtrack::cli
