#include "swarmtrack/transport/security.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>

#include "swarmtrack/protocol/packets.h"

namespace swarmtrack::transport {
namespace {

struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct Pkcs7Free {
  void operator()(PKCS7* p) const { PKCS7_free(p); }
};
struct StoreFree {
  void operator()(X509_STORE* s) const { X509_STORE_free(s); }
};
struct CrlFree {
  void operator()(X509_CRL* c) const { X509_CRL_free(c); }
};
struct StackFree {
  void operator()(STACK_OF(X509) * s) const { sk_X509_free(s); }
};
using Bio = std::unique_ptr<BIO, BioFree>;
using Cert = std::unique_ptr<X509, X509Free>;

TransportError Bad(const std::string& what, const std::string& path, const std::string& why) {
  return MakeError(Vendor::kInProcess, "security", -1, what + " '" + path + "': " + why);
}

std::string OpenSslReason() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "unknown OpenSSL error";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

/// The file is a readable regular file.
Status Readable(const std::string& what, const std::string& path) {
  if (path.empty()) return Bad(what, path, "no file given");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return Bad(what, path, "does not exist");
  if (!S_ISREG(st.st_mode)) return Bad(what, path, "is not a regular file");
  if (::access(path.c_str(), R_OK) != 0) return Bad(what, path, "is not readable");
  return {};
}

Result<Cert> ReadCert(const std::string& what, const std::string& path) {
  if (Status st = Readable(what, path); !st.ok()) return st.error();
  Bio bio(BIO_new_file(path.c_str(), "r"));
  if (!bio) return Bad(what, path, "cannot be opened");
  Cert cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) return Bad(what, path, "is not a PEM certificate (" + OpenSslReason() + ")");
  if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) >= 0) return Bad(what, path, "is not valid yet");
  if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) <= 0) return Bad(what, path, "has expired");
  return cert;
}

/// Verifies a clear-signed S/MIME document against `ca`.
Status VerifySigned(const std::string& what, const std::string& path, X509* ca) {
  if (Status st = Readable(what, path); !st.ok()) return st.error();
  Bio bio(BIO_new_file(path.c_str(), "r"));
  if (!bio) return Bad(what, path, "cannot be opened");
  BIO* content = nullptr;
  std::unique_ptr<PKCS7, Pkcs7Free> p7(SMIME_read_PKCS7(bio.get(), &content));
  Bio content_owner(content);
  if (!p7) return Bad(what, path, "is not an S/MIME signed document (" + OpenSslReason() + ")");
  std::unique_ptr<X509_STORE, StoreFree> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Bio out(BIO_new(BIO_s_mem()));
  // PKCS7_NOVERIFY would skip the signer's chain; we want it checked against the CA.
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    return Bad(what, path,
               "its signature does not verify against the permissions CA (tampered, or signed by "
               "another CA): " +
                   OpenSslReason());
  }
  return {};
}

}  // namespace

Status CheckSecurityFiles(const SecurityFiles& f) {
  auto id_ca = ReadCert("identity CA", f.identity_ca);
  if (!id_ca.ok()) return id_ca.error();
  auto cert = ReadCert("identity certificate", f.identity_certificate);
  if (!cert.ok()) return cert.error();
  {
    std::unique_ptr<EVP_PKEY, KeyFree> ca_key(X509_get_pubkey(id_ca.value().get()));
    if (!ca_key || X509_verify(cert.value().get(), ca_key.get()) != 1) {
      return Bad("identity certificate", f.identity_certificate,
                 "is not signed by the identity CA '" + f.identity_ca + "'");
    }
  }
  if (Status st = Readable("private key", f.private_key); !st.ok()) return st.error();
  {
    Bio bio(BIO_new_file(f.private_key.c_str(), "r"));
    std::unique_ptr<EVP_PKEY, KeyFree> key(bio ? PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr)
                                               : nullptr);
    if (!key) return Bad("private key", f.private_key, "is not a PEM private key (" + OpenSslReason() + ")");
    if (X509_check_private_key(cert.value().get(), key.get()) != 1) {
      ERR_clear_error();
      return Bad("private key", f.private_key, "does not belong to '" + f.identity_certificate + "'");
    }
  }
  auto perm_ca = ReadCert("permissions CA", f.permissions_ca);
  if (!perm_ca.ok()) return perm_ca.error();
  if (Status st = VerifySigned("governance", f.governance, perm_ca.value().get()); !st.ok()) return st;
  if (Status st = VerifySigned("permissions", f.permissions, perm_ca.value().get()); !st.ok()) return st;
  if (!f.identity_crl.empty()) {
    if (Status st = Readable("revocation list", f.identity_crl); !st.ok()) {
      TransportError e = st.error();
      e.message += " (made by an older `security init`? `swarmtrack security revoke DIR --none` writes one)";
      return e;
    }
    Bio bio(BIO_new_file(f.identity_crl.c_str(), "r"));
    std::unique_ptr<X509_CRL, CrlFree> crl(bio ? PEM_read_bio_X509_CRL(bio.get(), nullptr, nullptr, nullptr) : nullptr);
    if (!crl) return Bad("revocation list", f.identity_crl, "is not a PEM CRL (" + OpenSslReason() + ")");
    std::unique_ptr<EVP_PKEY, KeyFree> ca_key(X509_get_pubkey(id_ca.value().get()));
    if (!ca_key || X509_CRL_verify(crl.get(), ca_key.get()) != 1) {
      ERR_clear_error();
      return Bad("revocation list", f.identity_crl, "is not signed by the identity CA '" + f.identity_ca + "'");
    }
    const ASN1_TIME* next = X509_CRL_get0_nextUpdate(crl.get());
    if (next != nullptr && X509_cmp_current_time(next) <= 0) {
      return Bad("revocation list", f.identity_crl,
                 "has expired (every peer would refuse it): `swarmtrack security revoke DIR --none` renews it");
    }
    X509_REVOKED* entry = nullptr;
    if (X509_CRL_get0_by_cert(crl.get(), &entry, cert.value().get()) == 1) {
      return Bad("identity certificate", f.identity_certificate, "is revoked (listed in '" + f.identity_crl + "')");
    }
  }
  return {};
}

std::string SecurityIdentity(const std::string& role, int vehicle) {
  return vehicle >= 0 ? "v" + std::to_string(vehicle) + "-" + role : role;
}

SecurityFiles SecurityFilesIn(const std::string& dir, const std::string& role, Vendor vendor) {
  const std::string id = dir + "/identities/" + role + "/" + ToString(vendor) + "/";
  return SecurityFiles{.identity_ca = dir + "/identity_ca.pem",
                       .identity_certificate = id + "cert.pem",
                       .private_key = id + "key.pem",
                       .permissions_ca = dir + "/permissions_ca.pem",
                       .governance = dir + "/governance.p7s",
                       .permissions = id + "permissions.p7s",
                       .identity_crl = dir + "/identity_crl.pem"};
}

bool SenderMatchesPartition(VehicleId sender, const std::string& partition, std::string* why) {
  if (partition == "replay") return true;
  std::string bound;
  if (sender == protocol::kWorldSender) {
    // The recorder speaks as the ground (its lockstep acknowledgement, the only topic its
    // permissions let it publish), like the world.
    if (partition == "world" || partition == "recorder") return true;
    bound = "the world";
  } else {
    if (partition == "v" + std::to_string(sender)) return true;
    bound = "vehicle " + std::to_string(sender);
  }
  if (why != nullptr) {
    *why = "sample claims to come from " + bound + " but its writer is authenticated for partition '" +
           (partition.empty() ? std::string("(none)") : partition) + "'";
  }
  return false;
}

}  // namespace swarmtrack::transport
