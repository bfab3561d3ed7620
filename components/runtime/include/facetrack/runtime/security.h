// The keystore of a secure deployment (DDS Security: PKI-DH, Access-Permissions, AES-GCM-GMAC),
// without DDS: where its files are, how they are made (OpenSSL's libcrypto), and the checks a
// process runs on them before it creates a participant.
//
// Inputs:  a keystore folder and an identity (a component's name, or "tools").
// Outputs: the files' paths; certificates, keys and S/MIME-signed documents; for a check, the
//          warnings, or a SecurityError whose message is one line naming the file and the fault.
//
// Layout (`facetrack keystore init/add/permissions` writes it):
//   DIR/identity_ca.cert.pem      signs every participant's certificate
//   DIR/permissions_ca.cert.pem   signs governance and permissions; a separate CA, because with
//                                 one CA for both Fast DDS 2.9.1 trusts a chain it should not
//   DIR/governance.xml, .p7s      the domain's rules, signed
//   DIR/private/*.key.pem         the two CAs' keys (mode 0600, folder 0700)
//   DIR/enclaves/<identity>/      cert.pem, key.pem (0600), permissions.xml, permissions.p7s
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace facetrack::runtime::security {

class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Off: no security. On: a key others can read is a warning. Strict: it is a refusal.
enum class Mode { Off, On, Strict };

struct Files {
  std::string identity_ca, permissions_ca, governance;  // shared by every identity
  std::string certificate, private_key, permissions;    // this identity's
  std::string identity_ca_key, permissions_ca_key;      // only `keystore` reads these
  std::string enclave;                                  // the identity's folder
};
Files files_of(const std::string& keystore, const std::string& identity);

// The certificate subject of an identity: "CN=facetrack.<identity>", as its permissions grant names it.
std::string subject_of(const std::string& identity);

// Making (each throws SecurityError naming the file it could not write). A key file is created
// with mode 0600 and never overwritten.
// A self-signed CA certificate valid for `days`.
void make_ca(const std::string& common_name, int days, const std::string& cert_file, const std::string& key_file);
// A P-256 key and a certificate for `common_name` signed by the CA, valid from now +
// not_before_s to now + not_after_s (seconds, either may be negative).
void issue_certificate(const std::string& ca_cert_file, const std::string& ca_key_file, const std::string& common_name,
                       std::int64_t not_before_s, std::int64_t not_after_s, const std::string& cert_file,
                       const std::string& key_file);
// `text` signed by the CA as S/MIME (clear text, detached signature), as Fast DDS reads
// governance and permissions.
void sign_document(const std::string& ca_cert_file, const std::string& ca_key_file, const std::string& text,
                   const std::string& out_file);

// Checks what a participant of `identity` will load, as Fast DDS would, and what it would not
// say clearly: each file is there; the CAs are two; the certificate is signed by the identity CA,
// is within its validity and matches its key; governance and permissions verify against the
// permissions CA; the key is not readable by others (a warning, or a SecurityError when strict).
// With a `scope`, also that governance and permissions were made for that domain and robot (a
// keystore of another deployment would only make Fast DDS refuse the participant, in colour and
// many lines). Returns the warnings.
struct Scope {
  int domain = -1;    // -1: any
  std::string robot;  // "": any
};
std::vector<std::string> check(const std::string& keystore, const std::string& identity, Mode mode,
                               const Scope& scope = {});

// A signed document's clear text once its signature verifies against the CA; throws otherwise.
std::string verified_text(const std::string& signed_file, const std::string& ca_cert_file);

}  // namespace facetrack::runtime::security
