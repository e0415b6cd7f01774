// Bad discovery arguments, on a service and on the launcher, exit 2 with a message naming what is
// wrong, before any participant is created.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "swarmtrack/test_support/support.h"
#include "swarmtrack/transport/transport.h"

namespace {

using swarmtrack::test::Env;
using swarmtrack::test::RunCommand;
using Outcome = swarmtrack::test::CommandResult;

TEST(ServiceArguments, BadDiscoveryIsNamed) {
  const std::string bin = Env("SWARMTRACK_BIN_DIR");
  const std::string scenario = Env("SWARMTRACK_SOURCE_DIR") + "/scenarios/paper/tracking-eight.toml";
  ASSERT_FALSE(bin.empty());
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases{
      {"--discovery broadcast", "--discovery: expected unicast, multicast or server, got 'broadcast'"},
      {"--discovery server", "--discovery-server: expected A.B.C.D:PORT"},
      {"--discovery server --discovery-server 127.0.0.1:0", "port '0' is not in 1..65535"},
      {"--discovery server --discovery-server 127.0.0.1:11811 --dds cyclonedds",
       "not available on cyclonedds (it has no discovery-server client; vendors with one in this build: fastdds)"},
      {"--discovery-server 127.0.0.1:11811", "--discovery-server needs --discovery server"},
  };
  for (const auto& c : cases) {
    const Outcome o = RunCommand(bin + "/swarmtrack-estimator --vehicle 0 --scenario " + scenario + " " + c.args);
    EXPECT_EQ(o.status, 2) << c.args << "\n" << o.output;
    EXPECT_NE(o.output.find(c.message), std::string::npos) << c.args << "\n" << o.output;
  }
  const Outcome d = RunCommand(bin + "/swarmtrack-discovery --listen 127.0.0.1");
  EXPECT_EQ(d.status, 2) << d.output;
  EXPECT_NE(d.output.find("--listen: expected A.B.C.D:PORT"), std::string::npos) << d.output;
}

TEST(LaunchArguments, BadDiscoveryIsNamed) {
  const std::string launch = Env("SWARMTRACK_BIN_DIR") + "/swarmtrack launch " + Env("SWARMTRACK_SOURCE_DIR") +
                             "/scenarios/paper/tracking-eight.toml --quiet";
  struct Case {
    std::string args;
    std::string message;
  };
  std::vector<Case> cases{
      {"--discovery everyone", "--discovery: expected auto, unicast, multicast or server, got 'everyone'"},
      {"--discovery server --dds mixed", "--discovery server needs --dds fastdds"},
      {"--discovery server --dds cyclonedds", "--discovery server needs --dds fastdds"},
  };
  // Only where it is true: the host's lo may have been given MULTICAST by its owner.
  if (!swarmtrack::transport::LoopbackHasMulticast()) {
    cases.push_back({"--discovery multicast", "the loopback interface has no MULTICAST flag"});
  }
  for (const auto& c : cases) {
    const Outcome o = RunCommand(launch + " " + c.args);
    EXPECT_EQ(o.status, 2) << c.args << "\n" << o.output;
    EXPECT_NE(o.output.find(c.message), std::string::npos) << c.args << "\n" << o.output;
  }
}

}  // namespace
