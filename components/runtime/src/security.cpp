#include "facetrack/runtime/security.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>

namespace facetrack::runtime::security {

namespace fs = std::filesystem;

Files files_of(const std::string& keystore, const std::string& identity) {
  const fs::path root = keystore;
  const fs::path enclave = root / "enclaves" / identity;
  Files f;
  f.identity_ca = (root / "identity_ca.cert.pem").string();
  f.permissions_ca = (root / "permissions_ca.cert.pem").string();
  f.governance = (root / "governance.p7s").string();
  f.identity_ca_key = (root / "private" / "identity_ca.key.pem").string();
  f.permissions_ca_key = (root / "private" / "permissions_ca.key.pem").string();
  f.enclave = enclave.string();
  f.certificate = (enclave / "cert.pem").string();
  f.private_key = (enclave / "key.pem").string();
  f.permissions = (enclave / "permissions.p7s").string();
  return f;
}

std::string subject_of(const std::string& identity) { return "CN=facetrack." + identity; }

namespace {

struct Free {
  void operator()(BIO* b) const { BIO_free_all(b); }
  void operator()(X509* x) const { X509_free(x); }
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
  void operator()(X509_STORE* s) const { X509_STORE_free(s); }
  void operator()(X509_STORE_CTX* c) const { X509_STORE_CTX_free(c); }
  void operator()(PKCS7* p) const { PKCS7_free(p); }
  void operator()(X509_EXTENSION* e) const { X509_EXTENSION_free(e); }
};
template <class T>
using Ptr = std::unique_ptr<T, Free>;

// OpenSSL's last error, for a message: "" when it has none.
std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "";
  char text[256];
  ERR_error_string_n(e, text, sizeof text);
  return std::string(" (") + text + ")";
}

Ptr<BIO> open_read(const std::string& file, const char* what) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw SecurityError(file + ": " + what + " is missing");
  Ptr<BIO> b(BIO_new_file(file.c_str(), "r"));
  if (!b) throw SecurityError(file + ": cannot read the " + what + openssl_error());
  return b;
}

Ptr<X509> read_certificate(const std::string& file, const char* what) {
  auto b = open_read(file, what);
  Ptr<X509> x(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!x) throw SecurityError(file + ": not a PEM certificate (" + what + ")" + openssl_error());
  return x;
}

Ptr<EVP_PKEY> read_key(const std::string& file) {
  auto b = open_read(file, "private key");
  Ptr<EVP_PKEY> k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!k) throw SecurityError(file + ": not a PEM private key" + openssl_error());
  return k;
}

// A file only its owner may read: created new with mode 0600 (never over an existing one).
Ptr<BIO> create_private(const std::string& file) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) throw SecurityError(file + ": cannot create the key file: " + std::strerror(errno));
  FILE* out = ::fdopen(fd, "w");
  if (out == nullptr) {
    ::close(fd);
    throw SecurityError(file + ": cannot write: " + std::strerror(errno));
  }
  return Ptr<BIO>(BIO_new_fp(out, BIO_CLOSE));
}

Ptr<BIO> create_public(const std::string& file) {
  Ptr<BIO> b(BIO_new_file(file.c_str(), "w"));
  if (!b) throw SecurityError(file + ": cannot write" + openssl_error());
  return b;
}

Ptr<EVP_PKEY> new_key() {
  Ptr<EVP_PKEY> k(EVP_EC_gen("P-256"));
  if (!k) throw SecurityError("cannot make a P-256 key" + openssl_error());
  return k;
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  Ptr<X509_EXTENSION> ext(X509V3_EXT_conf_nid(nullptr, &ctx, nid, value));
  if (!ext || X509_add_ext(cert, ext.get(), -1) != 1) throw SecurityError("cannot add a certificate extension");
}

// A certificate for `common_name`'s key, signed by `issuer_key` (issuer null: self-signed).
Ptr<X509> make_certificate(const std::string& common_name, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key,
                           std::int64_t not_before_s, std::int64_t not_after_s, bool ca) {
  Ptr<X509> x(X509_new());
  X509_set_version(x.get(), 2);
  unsigned char serial[16];
  RAND_bytes(serial, sizeof serial);
  serial[0] &= 0x7f;  // a positive serial
  BIGNUM* bn = BN_bin2bn(serial, sizeof serial, nullptr);
  BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(x.get()));
  BN_free(bn);
  X509_gmtime_adj(X509_getm_notBefore(x.get()), static_cast<long>(not_before_s));
  X509_gmtime_adj(X509_getm_notAfter(x.get()), static_cast<long>(not_after_s));
  X509_set_pubkey(x.get(), key);
  X509_NAME* name = X509_get_subject_name(x.get());
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>(common_name.c_str()), -1,
                             -1, 0);
  X509_set_issuer_name(x.get(), issuer != nullptr ? X509_get_subject_name(issuer) : name);
  X509* issuer_cert = issuer != nullptr ? issuer : x.get();
  add_extension(x.get(), issuer_cert, NID_basic_constraints, ca ? "critical,CA:TRUE" : "CA:FALSE");
  add_extension(x.get(), issuer_cert, NID_subject_key_identifier, "hash");
  add_extension(x.get(), issuer_cert, NID_authority_key_identifier, "keyid:always");
  if (ca) add_extension(x.get(), issuer_cert, NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  if (X509_sign(x.get(), issuer_key != nullptr ? issuer_key : key, EVP_sha256()) == 0)
    throw SecurityError("cannot sign the certificate of " + common_name + openssl_error());
  return x;
}

void write_certificate(X509* x, const std::string& file) {
  auto b = create_public(file);
  if (PEM_write_bio_X509(b.get(), x) != 1) throw SecurityError(file + ": cannot write" + openssl_error());
}

void write_key(EVP_PKEY* k, const std::string& file) {
  auto b = create_private(file);
  if (PEM_write_bio_PrivateKey(b.get(), k, nullptr, nullptr, 0, nullptr, nullptr) != 1)
    throw SecurityError(file + ": cannot write" + openssl_error());
}

std::string time_text(const ASN1_TIME* t) {
  std::tm tm{};
  if (ASN1_TIME_to_tm(t, &tm) != 1) return "?";
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return text;
}

// Verifies `cert` against `ca` alone; "" or why not.
std::string verify_against(X509* cert, X509* ca) {
  Ptr<X509_STORE> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Ptr<X509_STORE_CTX> ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  if (X509_verify_cert(ctx.get()) == 1) return "";
  const int err = X509_STORE_CTX_get_error(ctx.get());
  if (err == X509_V_ERR_CERT_HAS_EXPIRED) return "the certificate expired on " + time_text(X509_get0_notAfter(cert));
  if (err == X509_V_ERR_CERT_NOT_YET_VALID)
    return "the certificate is not valid before " + time_text(X509_get0_notBefore(cert));
  if (err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY || err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT ||
      err == X509_V_ERR_CERT_SIGNATURE_FAILURE || err == X509_V_ERR_DEPTH_ZERO_SELF_SIGNED_CERT ||
      err == X509_V_ERR_SELF_SIGNED_CERT_IN_CHAIN)
    return std::string("not signed by the CA (") + X509_verify_cert_error_string(err) + ")";
  return X509_verify_cert_error_string(err);
}

}  // namespace

void make_ca(const std::string& common_name, int days, const std::string& cert_file, const std::string& key_file) {
  auto key = new_key();
  auto cert = make_certificate(common_name, key.get(), nullptr, nullptr, -60, std::int64_t{days} * 86400, true);
  write_key(key.get(), key_file);
  write_certificate(cert.get(), cert_file);
}

void issue_certificate(const std::string& ca_cert_file, const std::string& ca_key_file, const std::string& common_name,
                       std::int64_t not_before_s, std::int64_t not_after_s, const std::string& cert_file,
                       const std::string& key_file) {
  auto ca = read_certificate(ca_cert_file, "CA certificate");
  auto ca_key = read_key(ca_key_file);
  auto key = new_key();
  auto cert = make_certificate(common_name, key.get(), ca.get(), ca_key.get(), not_before_s, not_after_s, false);
  write_key(key.get(), key_file);
  write_certificate(cert.get(), cert_file);
}

void sign_document(const std::string& ca_cert_file, const std::string& ca_key_file, const std::string& text,
                   const std::string& out_file) {
  auto ca = read_certificate(ca_cert_file, "CA certificate");
  auto ca_key = read_key(ca_key_file);
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Ptr<BIO> in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Ptr<PKCS7> p7(PKCS7_sign(ca.get(), ca_key.get(), nullptr, in.get(), flags));
  if (!p7) throw SecurityError(out_file + ": cannot sign" + openssl_error());
  auto out = create_public(out_file);
  if (SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1)
    throw SecurityError(out_file + ": cannot write" + openssl_error());
}

std::string verified_text(const std::string& signed_file, const std::string& ca_cert_file) {
  auto ca = read_certificate(ca_cert_file, "permissions CA certificate");
  auto in = open_read(signed_file, "signed document");
  BIO* content = nullptr;
  Ptr<PKCS7> p7(SMIME_read_PKCS7(in.get(), &content));
  Ptr<BIO> content_owner(content);
  if (!p7) throw SecurityError(signed_file + ": not an S/MIME signed document" + openssl_error());
  Ptr<X509_STORE> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca.get());
  Ptr<BIO> out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    ERR_clear_error();
    throw SecurityError(signed_file + ": its signature does not verify against the permissions CA " + ca_cert_file +
                        " (the document was changed after signing, or another CA signed it)");
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, n > 0 ? static_cast<std::size_t>(n) : 0);
}

namespace {

// The number after the first "<domains><id>" of a signed document's text; -1 when there is none.
int domain_in(const std::string& text) {
  const std::string tag = "<domains><id>";
  const auto at = text.find(tag);
  if (at == std::string::npos) return -1;
  return std::atoi(text.c_str() + at + tag.size());
}

}  // namespace

std::vector<std::string> check(const std::string& keystore, const std::string& identity, Mode mode,
                               const Scope& scope) {
  std::vector<std::string> warnings;
  if (mode == Mode::Off) return warnings;
  std::error_code ec;
  if (!fs::is_directory(keystore, ec))
    throw SecurityError(keystore + ": no such keystore (facetrack keystore init " + keystore + " makes one)");
  const Files f = files_of(keystore, identity);
  if (!fs::is_directory(f.enclave, ec))
    throw SecurityError(f.enclave + ": no identity '" + identity + "' in the keystore (facetrack keystore add " +
                        keystore + " " + identity + ")");
  auto identity_ca = read_certificate(f.identity_ca, "identity CA certificate");
  auto permissions_ca = read_certificate(f.permissions_ca, "permissions CA certificate");
  if (X509_cmp(identity_ca.get(), permissions_ca.get()) == 0 ||
      X509_NAME_cmp(X509_get_subject_name(identity_ca.get()), X509_get_subject_name(permissions_ca.get())) == 0)
    throw SecurityError(f.permissions_ca + ": the permissions CA is the identity CA; they must be two (Fast DDS " +
                        "2.9.1 then trusts chains it should not)");
  auto cert = read_certificate(f.certificate, "certificate");
  if (const std::string why = verify_against(cert.get(), identity_ca.get()); !why.empty())
    throw SecurityError(f.certificate + ": " + why + ", identity CA " + f.identity_ca);
  struct stat st {};
  if (::stat(f.private_key.c_str(), &st) != 0) throw SecurityError(f.private_key + ": private key is missing");
  auto key = read_key(f.private_key);
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    throw SecurityError(f.private_key + ": this key is not the one of the certificate " + f.certificate);
  }
  if ((st.st_mode & 077) != 0) {
    char m[8];
    std::snprintf(m, sizeof m, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    const std::string why = f.private_key + ": the private key is readable by others (mode " + m + "); chmod 600 it";
    if (mode == Mode::Strict) throw SecurityError(why + " (refused: secure is strict)");
    warnings.push_back(why);
  }
  const std::string governance = verified_text(f.governance, f.permissions_ca);
  const std::string grants = verified_text(f.permissions, f.permissions_ca);
  if (grants.find("<subject_name>" + subject_of(identity) + "</subject_name>") == std::string::npos)
    throw SecurityError(f.permissions + ": grants nothing to " + subject_of(identity) + ", the subject of " +
                        f.certificate);
  const std::string remake = " (facetrack keystore permissions " + keystore + " CONFIG makes them for CONFIG)";
  for (const auto& [file, text] : {std::pair{f.governance, governance}, std::pair{f.permissions, grants}}) {
    const int made_for = domain_in(text);  // -1: not as `keystore permissions` writes it; Fast DDS will tell
    if (scope.domain >= 0 && made_for >= 0 && made_for != scope.domain)
      throw SecurityError(file + ": made for domain " + std::to_string(made_for) + ", not domain " +
                          std::to_string(scope.domain) + remake);
  }
  if (!scope.robot.empty()) {
    const std::string prefix = "<topic>facetrack/";
    const auto at = grants.find(prefix);
    const std::string robot =
        at == std::string::npos
            ? ""
            : grants.substr(at + prefix.size(), grants.find('/', at + prefix.size()) - at - prefix.size());
    if (at != std::string::npos && robot != scope.robot)
      throw SecurityError(f.permissions + ": grants robot '" + robot + "' its topics, not robot '" + scope.robot + "'" +
                          remake);
  }
  return warnings;
}

}  // namespace facetrack::runtime::security
