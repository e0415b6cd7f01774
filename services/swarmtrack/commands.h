#pragma once
/// Sub-commands of the `swarmtrack` command-line tool. Each takes the arguments after its name
/// (argv[0] is the sub-command name) and returns the process exit status.

namespace swarmtrack::cli {

int RunSimulate(int argc, char** argv);  ///< swarmtrack simulate (in-process simulator)
int RunPosition(int argc, char** argv);  ///< swarmtrack position (multi-camera positioning)
int RunLaunch(int argc, char** argv);    ///< swarmtrack launch (DDS services on localhost)
int RunSecurity(int argc, char** argv);  ///< swarmtrack security init (DDS Security material)

}  // namespace swarmtrack::cli
