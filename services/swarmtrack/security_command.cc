// swarmtrack security init DIR --vehicles N [--days D] [--force]
// swarmtrack security revoke DIR --identity NAME[,NAME...] | --none
// swarmtrack security topics   (what each role may publish: protocol/topic_names.h PublishGrants)
//
// The material itself is made by deploy/security/swarmtrack-security-{init,revoke} (openssl),
// installed beside this binary; this command finds the script and runs it, so that operators have
// one entry point.

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"
#include "swarmtrack/protocol/topic_names.h"

namespace swarmtrack::cli {
namespace {
void Usage(std::ostream& out) {
  out << "usage: swarmtrack security init DIR --vehicles N [--days D] [--force]\n"
         "       swarmtrack security revoke DIR --identity NAME[,NAME...] | --none\n\n"
         "  init    make a CA, one identity per process and vendor, a governance document (no\n"
         "          unauthenticated participants; discovery, liveliness and data encrypted) and per-role\n"
         "          permissions, all signed; certificates and grants expire after D days (default 365).\n"
         "          Then pass --security DIR to launch and to every service.\n"
         "  revoke  put both certificates of identity NAME (e.g. v3-estimator) into the CA's signed\n"
         "          revocation list DIR/identity_crl.pem, which every participant loads: its\n"
         "          handshakes are refused. Copy the CRL to every host and restart the processes.\n"
         "  topics  print what each role may publish (ROLE<TAB>TOPIC EXPRESSION, {v} = its vehicle):\n"
         "          the grants init signs.\n";
}
}  // namespace

int RunSecurity(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    Usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  if (std::strcmp(argv[1], "topics") == 0) {
    // For swarmtrack-security-init (it asks this binary, next to it, what each role may publish): one
    // line per grant, "ROLE<TAB>TOPIC EXPRESSION", from the one list of topic names.
    for (const char* role :
         {"world", "recorder", "replay", "sensing", "estimator", "control", "chameleon-sensing", "chameleon-control"}) {
      for (const auto& t : protocol::topic::PublishGrants(role)) std::cout << role << '\t' << t << '\n';
    }
    return 0;
  }
  if (std::strcmp(argv[1], "init") != 0 && std::strcmp(argv[1], "revoke") != 0) {
    std::cerr << "swarmtrack security: unknown sub-command '" << argv[1] << "'\n";
    Usage(std::cerr);
    return 2;
  }
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::string script = (self.parent_path() / ("swarmtrack-security-" + std::string(argv[1]))).string();
  if (ec || ::access(script.c_str(), X_OK) != 0) {
    std::cerr << "swarmtrack security: cannot find " << script << " (install or build tree incomplete)\n";
    return 1;
  }
  std::vector<char*> args{const_cast<char*>(script.c_str())};
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execv(script.c_str(), args.data());
  std::cerr << "swarmtrack security: cannot run " << script << ": " << std::strerror(errno) << "\n";
  return 1;
}

}  // namespace swarmtrack::cli
