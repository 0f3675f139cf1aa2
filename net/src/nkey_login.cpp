// Logging in with an nkey: the seed file is read, and the server's nonce signed with it.
//
// Why not libnats's own signer (natsOptions_SetNKeyFromSeed): libnats 3.4 base64-encodes the
// signature with a function that takes its input for a C string, so a signature whose first byte
// is 0 (one nonce in 256) goes out as no signature at all, and the server refuses the login
// ("Signature missing" in its debug log). This signer refuses such a signature itself, and
// Client::connect() retries on a fresh connection, which brings a fresh nonce; a reconnect that
// meets one simply fails that attempt, and the next attempt has a new nonce.
#include <string.h>

#include <cstdlib>
#include <fstream>

#include "avateer/net/security.h"
#include "client_impl.h"

namespace avateer::net::detail {
namespace {

constexpr std::size_t kMaxSeedFileBytes = 64 * 1024;  // a seed is 58 bytes, a .creds file ~1 KB

// A message for libnats to report (it frees it with free()).
char* library_string(const std::string& text) { return ::strdup(text.c_str()); }

}  // namespace

Result<std::string> read_user_seed_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error(ErrorKind::kIo, path.string(), "nkey_seed_file", "cannot open the seed file");
  std::string text(kMaxSeedFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) return Error(ErrorKind::kIo, path.string(), "nkey_seed_file", "cannot read the seed file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  Result<std::string> seed = text.size() > kMaxSeedFileBytes
                                 ? Result<std::string>(Error(ErrorKind::kTooLarge, path.string(), "nkey_seed_file",
                                                             "larger than " + std::to_string(kMaxSeedFileBytes) + " bytes: not a seed file"))
                                 : find_user_seed(text, path.string());
  ::explicit_bzero(text.data(), text.size());
  return seed;
}

extern "C" natsStatus sign_server_nonce(char** custom_error, unsigned char** signature, int* length, const char* nonce, void* closure) noexcept {
  auto* ev = static_cast<ConnectionEvents*>(closure);
  try {
    if (nonce == nullptr) {
      *custom_error = library_string("the server sent no nonce to sign");
      return NATS_ERR;
    }
    Result<std::string> seed = read_user_seed_file(ev->nkey_seed_file);
    if (!seed) {
      *custom_error = library_string(seed.error().message());
      return NATS_ERR;
    }
    const natsStatus s = nats_Sign(seed->c_str(), nonce, signature, length);
    ::explicit_bzero(seed->data(), seed->size());
    if (s != NATS_OK) return s;
    if (*length > 0 && (*signature)[0] == 0) {
      std::free(*signature);
      *signature = nullptr;
      *length = 0;
      ev->zero_signatures.fetch_add(1);
      *custom_error =
          library_string("the nonce's signature begins with a zero byte, which libnats 3.4 cannot send; a fresh connection brings a fresh nonce");
      return NATS_ERR;
    }
    return NATS_OK;
  } catch (...) {  // std::bad_alloc: nothing may unwind into libnats
    return NATS_NO_MEMORY;
  }
}

}  // namespace avateer::net::detail
