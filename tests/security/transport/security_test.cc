// DDS Security (ctest label `security`): the material of `swarmtrack security init`, and what a
// stranger, a foreign CA, bad files and a vehicle speaking for another get through (nothing), on
// every vendor and across vendors. Every attack test has a positive control in the same run: the
// genuine secured pair exchanges samples meanwhile, so "nothing got through" is measured over a
// window in which the channel demonstrably works, not over a sleep; with security off the attacker
// would read and inject (the transport's integration tests show that path works).

#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "swarmtrack/test_support/support.h"
#include "../../unit/transport/samples.h"
#include "swarmtrack/transport/transport.h"

namespace swarmtrack::transport {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? v : "";
}

int RunShell(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Two security directories shared by the tests: the swarm's, and one of another CA.
class SecurityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new std::string(fs::temp_directory_path() / ("swarmtrack-security-" + std::to_string(getpid())));
    fs::create_directories(*root_);
    const std::string init = Env("SWARMTRACK_BIN_DIR") + "/swarmtrack-security-init";
    ASSERT_EQ(RunShell(init + " " + Swarm() + " --vehicles 2 --roles world,sensing,estimator,control >/dev/null"), 0)
        << init;
    ASSERT_EQ(RunShell(init + " " + Other() + " --vehicles 1 --roles estimator >/dev/null"), 0) << init;
    // The swarm's material with v0-estimator revoked (the CA's CRL lists both its certificates).
    const std::string revoke = Env("SWARMTRACK_BIN_DIR") + "/swarmtrack security revoke";
    ASSERT_EQ(RunShell("cp -r " + Swarm() + " " + Revoked() + " && " + revoke + " " + Revoked() +
                       " --identity v0-estimator >/dev/null"),
              0)
        << revoke;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*root_, ec);
    delete root_;
  }
  static std::string Swarm() { return *root_ + "/swarm"; }
  static std::string Other() { return *root_ + "/other"; }
  static std::string Revoked() { return *root_ + "/revoked"; }
  static std::string Dir(const std::string& name) { return *root_ + "/" + name; }

  /// A participant with identity `role` of `dir` (writers in `partition`).
  static Result<std::unique_ptr<Transport>> Secured(Vendor v, std::uint32_t domain, const std::string& dir,
                                                    const std::string& role, const std::string& partition,
                                                    bool check_files = true) {
    TransportOptions o;
    o.domain_id = domain;
    o.topic_prefix = Prefix();
    o.name = role;
    o.security = SecurityOptions{.files = SecurityFilesIn(dir, role, v),
                                 .writer_partition = partition,
                                 .bind_senders = true,
                                 .check_files = check_files};
    return MakeTransport(v, o);
  }
  static Result<std::unique_ptr<Transport>> Plain(Vendor v, std::uint32_t domain) {
    TransportOptions o;
    o.domain_id = domain;
    o.topic_prefix = Prefix();
    o.name = "stranger";
    return MakeTransport(v, o);
  }
  static std::string Prefix() { return "sec" + std::to_string(getpid()) + "/"; }

  static std::string* root_;
};
std::string* SecurityTest::root_ = nullptr;

/// Genuine traffic from `genuine` (identity v1-estimator, sender 1) to `receiver` (world); with
/// `forge`, `genuine` also writes packets claiming sender 0. Returns when the receiver has 20
/// genuine samples (or after 30 s): *genuine_in, and *forged_in = samples claiming sender 0 the
/// receiver accepted (from `genuine` or from any attacker running meanwhile).
void Exchange(Transport& genuine, Transport& receiver, bool forge, std::size_t* genuine_in, std::size_t* forged_in) {
  auto w = genuine.CreateWriter<ConsensusPacket>();
  auto r = receiver.CreateReader<ConsensusPacket>();
  ASSERT_TRUE(w.ok()) << w.error().ToString();
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_TRUE((*w)->WaitForReaders(1, 30s).value()) << "the secured pair never matched";
  *genuine_in = *forged_in = 0;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  for (std::uint64_t k = 1; *genuine_in < 20 && std::chrono::steady_clock::now() < deadline; ++k) {
    ASSERT_TRUE((*w)->Write(testing::MakeConsensus(1, k)).ok());
    if (forge) {
      ASSERT_TRUE((*w)->Write(testing::MakeConsensus(0, k)).ok());
    }
    auto got = (*r)->WaitTake(100ms);
    ASSERT_TRUE(got.ok()) << got.error().ToString();
    for (const auto& p : got.value()) (p.header.sender == 1 ? *genuine_in : *forged_in) += 1;
  }
}

/// A hostile process (security_attacker) on `domain`: `extra` are its credentials (none = a
/// stranger). It reads the consensus topic and injects packets claiming vehicle 0 until Stop().
class Attacker {
 public:
  Attacker(Vendor v, std::uint32_t domain, const std::string& prefix, std::vector<std::string> extra)
      : child_([&] {
          std::vector<std::string> a{SWARMTRACK_ATTACKER_PATH, "--vendor", ToString(v), "--domain",
                                     std::to_string(domain),   "--prefix", prefix};
          for (auto& e : extra) a.push_back(std::move(e));
          return a;
        }()) {
    // Fast DDS logs to stdout too: skip its lines.
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (std::chrono::steady_clock::now() < deadline) {
      std::string line = child_.ReadLine(60s);
      if (line.empty() || line.rfind("READY", 0) == 0 || line.rfind("REFUSED", 0) == 0) {
        first_line_ = std::move(line);
        break;
      }
    }
  }
  /// "READY", or "REFUSED ..." when DDS Security refused its participant or endpoints.
  const std::string& state() const { return first_line_; }
  /// Whether it printed `line` within `timeout` (other lines are skipped).
  bool Said(const std::string& line, std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      const std::string got = child_.ReadLine(
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()));
      if (got.empty()) return false;
      if (got.rfind(line, 0) == 0) return true;
    }
    return false;
  }
  /// Stops it; the genuine packets it read (-1 if it did not say).
  long Stop() {
    child_.Terminate();
    const std::string key = "FINAL stolen=";
    for (std::string line = child_.ReadLine(10s); !line.empty(); line = child_.ReadLine(10s)) {
      if (line.rfind(key, 0) == 0) return std::stol(line.substr(key.size()));
    }
    return -1;
  }

 private:
  swarmtrack::test::Child child_;
  std::string first_line_;
};

struct Pair {
  Vendor genuine, receiver;
};
std::string Name(Vendor v) { return ToString(v); }

class SecurityPairTest : public SecurityTest, public ::testing::WithParamInterface<Pair> {
 protected:
  std::uint32_t Domain(std::uint32_t base) const {
    return base + static_cast<std::uint32_t>(GetParam().genuine) * 3 + static_cast<std::uint32_t>(GetParam().receiver);
  }
};

TEST_P(SecurityPairTest, SecuredPairExchanges) {
  auto g = Secured(GetParam().genuine, Domain(60), Swarm(), "v1-estimator", "v1");
  auto r = Secured(GetParam().receiver, Domain(60), Swarm(), "world", "world");
  ASSERT_TRUE(g.ok()) << g.error().ToString();
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  std::size_t in = 0, forged = 0;
  Exchange(**g, **r, false, &in, &forged);
  EXPECT_GE(in, 20U);
}

/// The genuine pair exchanges while `attacker` runs: it must read none of it and inject nothing.
void ExpectKeptOut(Transport& genuine, Transport& receiver, Attacker& attacker) {
  std::size_t in = 0, forged = 0;
  Exchange(genuine, receiver, false, &in, &forged);
  const long stolen = attacker.Stop();
  EXPECT_GE(in, 20U);
  EXPECT_EQ(stolen, 0) << "the attacker read the swarm's consensus (attacker: " << attacker.state() << ")";
  EXPECT_EQ(forged, 0U) << "the attacker injected consensus packets (attacker: " << attacker.state() << ")";
}

TEST_P(SecurityPairTest, StrangerWithoutCredentialsNeitherReadsNorInjects) {
  auto g = Secured(GetParam().genuine, Domain(70), Swarm(), "v1-estimator", "v1");
  auto r = Secured(GetParam().receiver, Domain(70), Swarm(), "world", "world");
  ASSERT_TRUE(g.ok() && r.ok());
  Attacker a(GetParam().genuine, Domain(70), Prefix(), {});
  ASSERT_EQ(a.state(), "READY");  // an unsecured participant gets its endpoints (and nothing else)
  ExpectKeptOut(**g, **r, a);
}

TEST_P(SecurityPairTest, ForeignCaNeitherReadsNorInjects) {
  auto g = Secured(GetParam().genuine, Domain(80), Swarm(), "v1-estimator", "v1");
  auto r = Secured(GetParam().receiver, Domain(80), Swarm(), "world", "world");
  ASSERT_TRUE(g.ok() && r.ok());
  // A complete, self-consistent identity of another CA (passes its own local checks).
  Attacker a(GetParam().genuine, Domain(80), Prefix(),
             {"--dir", Other(), "--role", "v0-estimator", "--partition", "v0"});
  ASSERT_EQ(a.state(), "READY");
  ExpectKeptOut(**g, **r, a);
}

TEST_P(SecurityPairTest, VehicleCannotSpeakAsAnother) {
  // Identity v1-estimator, authentic, also writes consensus packets that claim vehicle 0.
  auto g = Secured(GetParam().genuine, Domain(90), Swarm(), "v1-estimator", "v1");
  auto r = Secured(GetParam().receiver, Domain(90), Swarm(), "world", "world");
  ASSERT_TRUE(g.ok() && r.ok());
  std::size_t in = 0, forged = 0;
  Exchange(**g, **r, true, &in, &forged);
  EXPECT_GE(in, 20U);
  EXPECT_EQ(forged, 0U) << "vehicle 1's identity spoke as vehicle 0";
}

TEST_P(SecurityPairTest, SensingIdentityCannotWriteSetpoints) {
  // One participant at a time: Cyclone keeps one security context per domain and process.
  {
    auto s = Secured(GetParam().genuine, Domain(100), Swarm(), "v0-sensing", "v0");
    ASSERT_TRUE(s.ok()) << s.error().ToString();
    auto w = (*s)->CreateWriter<SetpointPacket>();
    EXPECT_FALSE(w.ok()) << "the sensing identity got a setpoint writer";
  }
  auto c = Secured(GetParam().genuine, Domain(100), Swarm(), "v0-control", "v0");
  ASSERT_TRUE(c.ok()) << c.error().ToString();
  auto cw = (*c)->CreateWriter<SetpointPacket>();
  EXPECT_TRUE(cw.ok()) << "control must be allowed its setpoints: " << cw.error().ToString();
}

TEST_P(SecurityPairTest, PublishingOutsideTheOwnPartitionIsRefused) {
  // Permissions bind v1's identity to partition v1: asking for v0's partition gives no writer.
  auto s = Secured(GetParam().genuine, Domain(110), Swarm(), "v1-estimator", "v0");
  if (!s.ok()) return;  // refused at the participant already: fine
  auto w = (*s)->CreateWriter<ConsensusPacket>();
  EXPECT_FALSE(w.ok()) << "vehicle 1's identity got a writer in vehicle 0's partition";
}

/// Revocation (`swarmtrack security revoke --identity v0-estimator`): the genuine pair loads the
/// CRL (SecurityFilesIn gives it) and exchanges while v0-estimator, with its own certificate and key
/// (valid, not expired) but ignoring the CRL, tries to read and inject: nothing gets through. The
/// control first, in the same domain: with the swarm's CRL (nothing revoked) the same attacker reads
/// the genuine traffic, so what keeps it out afterwards is the revocation.
TEST_P(SecurityPairTest, RevokedIdentityNeitherReadsNorInjects) {
  // 216-219, one per vendor pair.
  const std::uint32_t domain = 216 + 2 * (GetParam().genuine == Vendor::kCycloneDds ? 1U : 0U) +
                               (GetParam().receiver == Vendor::kCycloneDds ? 1U : 0U);
  const std::vector<std::string> revoked_identity{"--role", "v0-estimator", "--partition", "v0", "--no-crl"};
  auto with_dir = [&](const std::string& dir) {
    std::vector<std::string> a{"--dir", dir};
    a.insert(a.end(), revoked_identity.begin(), revoked_identity.end());
    return a;
  };
  {
    SCOPED_TRACE("control: nothing revoked");
    auto g = Secured(GetParam().genuine, domain, Swarm(), "v1-estimator", "v1");
    auto r = Secured(GetParam().receiver, domain, Swarm(), "world", "world");
    ASSERT_TRUE(g.ok() && r.ok());
    Attacker a(GetParam().genuine, domain, Prefix(), with_dir(Swarm()));
    ASSERT_EQ(a.state(), "READY");
    auto w = (*g)->CreateWriter<ConsensusPacket>();
    ASSERT_TRUE(w.ok()) << w.error().ToString();
    // The genuine writer keeps writing (in a thread) until the not-yet-revoked identity read 20.
    std::atomic<bool> done{false};
    std::thread writer([&] {
      for (std::uint64_t k = 1; !done; ++k) {
        (void)(*w)->Write(testing::MakeConsensus(1, k));
        std::this_thread::sleep_for(20ms);  // pacing of the writes, not a synchronisation
      }
    });
    const bool heard = a.Said("RECEIVED 20", 90s);
    done = true;
    writer.join();
    EXPECT_TRUE(heard) << "the identity, not revoked, never read the genuine traffic: the control failed";
    EXPECT_GE(a.Stop(), 20);
  }
  {
    SCOPED_TRACE("v0-estimator revoked");
    auto g = Secured(GetParam().genuine, domain, Revoked(), "v1-estimator", "v1");
    auto r = Secured(GetParam().receiver, domain, Revoked(), "world", "world");
    ASSERT_TRUE(g.ok()) << g.error().ToString();
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    Attacker a(GetParam().genuine, domain, Prefix(), with_dir(Revoked()));
    ASSERT_EQ(a.state(), "READY");  // its own participant starts: the peers refuse it
    ExpectKeptOut(**g, **r, a);
  }
  // The revoked identity honouring the CRL is refused at start, naming it.
  const Status st = CheckSecurityFiles(SecurityFilesIn(Revoked(), "v0-estimator", GetParam().genuine));
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("is revoked"), std::string::npos) << st.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Vendors, SecurityPairTest,
    ::testing::Values(Pair{Vendor::kFastDds, Vendor::kFastDds}, Pair{Vendor::kCycloneDds, Vendor::kCycloneDds},
                      Pair{Vendor::kFastDds, Vendor::kCycloneDds}, Pair{Vendor::kCycloneDds, Vendor::kFastDds}),
    [](const ::testing::TestParamInfo<Pair>& i) { return Name(i.param.genuine) + "_to_" + Name(i.param.receiver); });

// ---- files: clear errors before anything starts ----

/// Re-signs a copy of `role`'s certificate with the swarm CA, valid from 20 to 10 days ago.
std::string MakeExpiredCopy(const std::string& swarm, const std::string& role, Vendor v, const std::string& out_dir) {
  fs::create_directories(out_dir);
  const SecurityFiles f = SecurityFilesIn(swarm, role, v);
  auto read_cert = [](const std::string& p) {
    FILE* fp = std::fopen(p.c_str(), "r");
    X509* x = fp != nullptr ? PEM_read_X509(fp, nullptr, nullptr, nullptr) : nullptr;
    if (fp != nullptr) std::fclose(fp);
    return x;
  };
  X509* cert = read_cert(f.identity_certificate);
  X509* ca = read_cert(f.identity_ca);
  FILE* kf = std::fopen((swarm + "/ca/ca_key.pem").c_str(), "r");
  EVP_PKEY* ca_key = kf != nullptr ? PEM_read_PrivateKey(kf, nullptr, nullptr, nullptr) : nullptr;
  if (kf != nullptr) std::fclose(kf);
  if (cert == nullptr || ca == nullptr || ca_key == nullptr) return {};
  X509_gmtime_adj(X509_getm_notBefore(cert), -20L * 86400);
  X509_gmtime_adj(X509_getm_notAfter(cert), -10L * 86400);
  X509_set_issuer_name(cert, X509_get_subject_name(ca));
  X509_sign(cert, ca_key, EVP_sha256());
  const std::string path = out_dir + "/cert.pem";
  FILE* o = std::fopen(path.c_str(), "w");
  PEM_write_X509(o, cert);
  std::fclose(o);
  X509_free(cert);
  X509_free(ca);
  EVP_PKEY_free(ca_key);
  return path;
}

TEST_F(SecurityTest, BadFilesAreNamed) {
  SecurityFiles f = SecurityFilesIn(Swarm(), "v0-estimator", Vendor::kFastDds);
  ASSERT_TRUE(CheckSecurityFiles(f).ok()) << CheckSecurityFiles(f).error().message;

  SecurityFiles missing = SecurityFilesIn(Dir("nowhere"), "v0-estimator", Vendor::kFastDds);
  auto st = CheckSecurityFiles(missing);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("identity_ca.pem"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("does not exist"), std::string::npos) << st.error().message;

  SecurityFiles wrong_ca = f;
  wrong_ca.identity_ca = Other() + "/identity_ca.pem";
  st = CheckSecurityFiles(wrong_ca);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("not signed by the identity CA"), std::string::npos) << st.error().message;

  SecurityFiles wrong_key = f;
  wrong_key.private_key = SecurityFilesIn(Swarm(), "v1-estimator", Vendor::kFastDds).private_key;
  st = CheckSecurityFiles(wrong_key);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("does not belong"), std::string::npos) << st.error().message;

  SecurityFiles garbage_key = f;
  garbage_key.private_key = f.governance;  // readable, not a key
  st = CheckSecurityFiles(garbage_key);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("not a PEM private key"), std::string::npos) << st.error().message;

  // Tampered permissions: widen the partition in the signed text.
  const std::string tampered = Dir("tampered.p7s");
  std::string text = ReadFile(f.permissions);
  const auto at = text.find("<partition>v0</partition>");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::string("<partition>v0</partition>").size(), "<partition>*</partition> ");
  std::ofstream(tampered) << text;
  SecurityFiles bad_perm = f;
  bad_perm.permissions = tampered;
  st = CheckSecurityFiles(bad_perm);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("tampered.p7s"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("does not verify"), std::string::npos) << st.error().message;

  const std::string expired = MakeExpiredCopy(Swarm(), "v0-estimator", Vendor::kFastDds, Dir("expired"));
  ASSERT_FALSE(expired.empty());
  SecurityFiles old = f;
  old.identity_certificate = expired;
  st = CheckSecurityFiles(old);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("has expired"), std::string::npos) << st.error().message;

  // The revocation list: missing (an older directory), or signed by another CA.
  SecurityFiles no_crl = f;
  no_crl.identity_crl = Dir("nowhere/identity_crl.pem");
  st = CheckSecurityFiles(no_crl);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("identity_crl.pem': does not exist"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("security revoke DIR --none"), std::string::npos) << st.error().message;
  SecurityFiles foreign_crl = f;
  foreign_crl.identity_crl = Other() + "/identity_crl.pem";
  st = CheckSecurityFiles(foreign_crl);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("revocation list"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("not signed by the identity CA"), std::string::npos) << st.error().message;
  SecurityFiles garbage_crl = f;
  garbage_crl.identity_crl = f.identity_ca;  // readable PEM, not a CRL
  st = CheckSecurityFiles(garbage_crl);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("is not a PEM CRL"), std::string::npos) << st.error().message;

  // MakeTransport refuses before creating anything, on both vendors.
  for (Vendor v : {Vendor::kFastDds, Vendor::kCycloneDds}) {
    auto t = Secured(v, 120, Dir("nowhere"), "world", "world");
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find("identity_ca.pem"), std::string::npos) << t.error().ToString();
  }
}

/// An identity whose permissions do not grant the consensus topic (v0-sensing) gets a reader and no
/// writer: security_attacker says so ("REFUSED writer"), never READY.
TEST_F(SecurityTest, AttackerSaysWhenItsWriterIsRefused) {
  for (Vendor v : {Vendor::kFastDds, Vendor::kCycloneDds}) {
    SCOPED_TRACE(ToString(v));
    Attacker a(v, 220, Prefix(), {"--dir", Swarm(), "--role", "v0-sensing", "--partition", "v0"});
    EXPECT_EQ(a.state().rfind("REFUSED writer", 0), 0U) << a.state();
    a.Stop();
  }
}

/// Attackers whose files are bad, with our own checks skipped: the vendors refuse them, locally or
/// at the peers. Either way nothing is read or injected.
TEST_F(SecurityTest, ExpiredOrTamperedIdentitiesNeitherReadNorInject) {
  for (Vendor v : {Vendor::kFastDds, Vendor::kCycloneDds}) {
    SCOPED_TRACE(ToString(v));
    const std::uint32_t domain = v == Vendor::kFastDds ? 121 : 122;
    const std::string dir = Dir(std::string("attacker-") + ToString(v));
    // An identity directory like the swarm's, with v0-estimator's certificate expired and
    // v1-estimator's permissions tampered.
    ASSERT_EQ(RunShell("cp -r " + Swarm() + " " + dir), 0);
    const SecurityFiles e = SecurityFilesIn(dir, "v0-estimator", v);
    const std::string expired = MakeExpiredCopy(Swarm(), "v0-estimator", v, dir + "/expired-tmp");
    ASSERT_FALSE(expired.empty());
    fs::copy_file(expired, e.identity_certificate, fs::copy_options::overwrite_existing);
    const SecurityFiles t = SecurityFilesIn(dir, "v1-estimator", v);
    std::string text = ReadFile(t.permissions);
    const auto at = text.find("<partition>v1</partition>");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, std::string("<partition>v1</partition>").size(), "<partition>*</partition> ");
    std::ofstream(t.permissions) << text;

    auto g = Secured(v, domain, Swarm(), "v1-estimator", "v1");
    auto r = Secured(v, domain, Swarm(), "world", "world");
    ASSERT_TRUE(g.ok() && r.ok());
    for (const char* role : {"v0-estimator", "v1-estimator"}) {
      SCOPED_TRACE(role);
      Attacker a(v, domain, Prefix(),
                 {"--dir", dir, "--role", role, "--partition", role[1] == '0' ? "v0" : "v1", "--no-check"});
      ASSERT_FALSE(a.state().empty()) << "the attacker said nothing";
      ExpectKeptOut(**g, **r, a);
    }
  }
}

}  // namespace
}  // namespace swarmtrack::transport
