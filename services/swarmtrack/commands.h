#pragma once
/// Sub-commands of the `swarmtrack` command-line tool. Each takes the arguments after its name
/// (argv[0] is the sub-command name) and returns the process exit status.

namespace swarmtrack::cli {

int RunSimulate(int argc, char** argv);  ///< swarmtrack simulate (in-process simulator)
int RunPosition(int argc, char** argv);  ///< swarmtrack position (multi-camera positioning)
int RunLaunch(int argc, char** argv);    ///< swarmtrack launch (DDS services on localhost)
int RunReport(int argc, char** argv);    ///< swarmtrack report (run report from a recording)
int RunPlanShots(int argc, char** argv);  ///< swarmtrack plan-shots (videography shot assignment)

}  // namespace swarmtrack::cli
