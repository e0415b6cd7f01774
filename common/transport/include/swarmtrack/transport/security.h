#pragma once
/// DDS Security (authentication, access control, encryption) for a participant, the same on every
/// vendor: the builtin plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC) with files made by
/// `swarmtrack security init` (deploy/security/). QOS.md, "Security", says what is protected.

#include <cstdint>
#include <string>

#include "swarmtrack/core/types.h"  // VehicleId
#include "swarmtrack/transport/result.h"

namespace swarmtrack::transport {

/// The six files of one identity (absolute or relative paths; the vendors get `file:` URIs).
struct SecurityFiles {
  std::string identity_ca;           ///< PEM, the CA that signs every identity certificate
  std::string identity_certificate;  ///< PEM, this participant's certificate
  std::string private_key;           ///< PEM, its private key
  std::string permissions_ca;        ///< PEM, the CA that signs governance and permissions
  std::string governance;            ///< S/MIME-signed governance document (.p7s)
  std::string permissions;           ///< S/MIME-signed permissions of this identity (.p7s)
  /// PEM, the identity CA's certificate revocation list; a peer whose certificate is in it fails
  /// the handshake (both vendors' PKI-DH). "" = none.
  std::string identity_crl;
};

/// Security of one participant.
struct SecurityOptions {
  SecurityFiles files;
  /// The only partition this participant's writers publish in: "v<N>" for a vehicle's process,
  /// else the role ("world", "recorder", "replay"). The identity's permissions allow publishing in
  /// it alone, so a sample's partition is authenticated. Readers subscribe to every partition.
  std::string writer_partition;
  /// Readers reject (and count as rejected) a sample whose header.sender is not the one its
  /// writer's partition is bound to: "v<N>" only speaks as vehicle N, "world" and "recorder" only as
  /// the world (protocol::kWorldSender; the recorder's permissions allow its step acknowledgement
  /// alone); "replay" may speak as anyone (it re-publishes a recording).
  bool bind_senders = true;
  /// false skips CheckSecurityFiles in MakeTransport: only for tests that play an attacker with bad
  /// files (the vendors still validate them, locally and at the peers).
  bool check_files = true;
};

/// Checks every file before a participant is created, so that a bad directory is an error naming
/// the file instead of a vendor's generic failure (or, on Fast DDS with a wrong plugin name, an
/// insecure participant): each file exists and is readable; the certificates parse, are within their
/// validity period and are signed by the identity CA; the private key belongs to the certificate;
/// the governance and permissions documents verify against the permissions CA; the CRL (if any)
/// is signed by the identity CA, current, and does not list this participant's certificate.
Status CheckSecurityFiles(const SecurityFiles& files);

/// The identity of a process in a directory made by `swarmtrack security init`: "v<vehicle>-<role>"
/// for a vehicle's process (vehicle >= 0), else "<role>"; role: "world", "sensing", "estimator",
/// "control", "chameleon-sensing", "chameleon-control", "recorder", "replay".
std::string SecurityIdentity(const std::string& role, int vehicle);

/// The files of identity `role` ("world", "v3-estimator", ...) for `vendor` in a directory made by
/// `swarmtrack security init`: DIR/identity_ca.pem, DIR/permissions_ca.pem, DIR/governance.p7s,
/// DIR/identity_crl.pem and DIR/identities/ROLE/VENDOR/{cert.pem,key.pem,permissions.p7s} (VENDOR
/// "fastdds" | "cyclonedds").
SecurityFiles SecurityFilesIn(const std::string& dir, const std::string& role, Vendor vendor);

/// Whether a sample claiming `sender` may come from a writer in `partition` (see bind_senders).
/// On false, *why (if given) says what was claimed against what was authenticated.
bool SenderMatchesPartition(VehicleId sender, const std::string& partition, std::string* why);

}  // namespace swarmtrack::transport
