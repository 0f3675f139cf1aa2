// Security: permissions per user, and the nats-server authorization / tls config text.
#include "avateer/net/security.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <set>

#include "avateer/data_schema/names.h"
#include "avateer/net/assets.h"
#include "avateer/net/channel.h"
#include "avateer/net/presence.h"

namespace avateer::net {
namespace {

constexpr const char* kConfigSource = "AuthConfig";
constexpr std::string_view kInboxPattern = "_INBOX.>";
// An nkey: 1 prefix byte + 32 key bytes + 2 CRC bytes = 35 bytes = 56 base32 characters.
constexpr std::size_t kNkeyChars = 56;
constexpr std::size_t kNkeyBytes = 35;
constexpr std::uint8_t kNkeyUserPrefix = 20 << 3;  // 'U'
// A seed: 2 prefix bytes (seed, then key type) + 32 bytes + 2 CRC bytes = 36 bytes = 58 characters.
constexpr std::size_t kSeedChars = 58;
constexpr std::size_t kSeedBytes = 36;
constexpr std::uint8_t kSeedPrefix = 18 << 3;  // 'S'

Error invalid(std::string source, std::string field, std::string what) {
  return Error(ErrorKind::kInvalid, std::move(source), std::move(field), std::move(what));
}

std::string indexed(std::string_view name, std::size_t i) { return std::string(name) + "[" + std::to_string(i) + "]"; }

// CRC-16/XMODEM (polynomial 0x1021, initial value 0), as nkeys use it.
std::uint16_t crc16(const std::uint8_t* bytes, std::size_t n) {
  std::uint16_t crc = 0;
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ (bytes[i] << 8));
    for (int bit = 0; bit < 8; ++bit) crc = static_cast<std::uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
  }
  return crc;
}

// Decodes the base32 ([A-Z2-7]) of an nkey or a seed into exactly `n` bytes whose last two are
// the CRC-16 of the others (little-endian).
bool decode_nkey(std::string_view s, std::uint8_t* raw, std::size_t n) {
  std::uint32_t buffer = 0;
  int bits = 0;
  std::size_t got = 0;
  for (char c : s) {
    int v;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= '2' && c <= '7')
      v = c - '2' + 26;
    else
      return false;
    buffer = (buffer << 5) | static_cast<std::uint32_t>(v);
    bits += 5;
    if (bits >= 8) {
      bits -= 8;
      if (got == n) return false;
      raw[got++] = static_cast<std::uint8_t>(buffer >> bits);
      buffer &= (1u << bits) - 1;
    }
  }
  if (got != n || n < 3) return false;
  const std::uint16_t stored = static_cast<std::uint16_t>(raw[n - 2] | (raw[n - 1] << 8));
  return crc16(raw, n - 2) == stored;
}

// `avateer.<room>.<tail>`; the names are valid.
std::string room_subject(std::string_view room, std::string_view tail) {
  std::string s(kSubjectPrefix);
  s.append(".").append(room).append(".").append(tail);
  return s;
}

std::string json_list(const std::vector<std::string>& items) {
  std::string s = "[";
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + quote_nats_config_string(items[i]);
  return s + "]";
}

Status check_tls(const TlsFiles& tls) {
  if (tls.cert_file.empty()) return invalid(kConfigSource, "tls.cert_file", "expected the server's certificate file");
  if (tls.key_file.empty()) return invalid(kConfigSource, "tls.key_file", "expected the server's private key file");
  if (tls.verify_clients && tls.ca_file.empty()) {
    return invalid(kConfigSource, "tls.ca_file", "verify_clients needs the CA file that client certificates chain to");
  }
  if (tls.handshake_timeout.count() <= 0) {
    return invalid(kConfigSource, "tls.handshake_timeout", "expected > 0 ms, found " + std::to_string(tls.handshake_timeout.count()));
  }
  return Ok{};
}

void append_user(std::string& out, const UserGrant& u, const SubjectPermissions& p) {
  out += "    {\n";
  if (u.nkey_public.empty()) {
    out += "      user: " + quote_nats_config_string(u.user) + "\n";
    out += "      password: " + quote_nats_config_string(u.password) + "\n";
  } else {
    out += "      nkey: " + quote_nats_config_string(u.nkey_public) + "  # user " + u.user + "\n";
  }
  out += "      permissions: {\n";
  out += "        publish: { allow: " + json_list(p.publish) + " }\n";
  out += "        subscribe: { allow: " + json_list(p.subscribe) + " }\n";
  out += "        allow_responses: true\n";
  out += "      }\n";
  out += "    }\n";
}

}  // namespace

bool is_safe_nats_credential(std::string_view s) {
  if (s.empty() || s.size() > kMaxCredentialBytes) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return c >= 0x20 && c <= 0x7e && c != '"' && c != '\\'; });
}

bool is_valid_user_nkey(std::string_view s) {
  std::array<std::uint8_t, kNkeyBytes> raw{};
  return s.size() == kNkeyChars && decode_nkey(s, raw.data(), raw.size()) && raw[0] == kNkeyUserPrefix;
}

bool is_valid_user_seed(std::string_view s) {
  std::array<std::uint8_t, kSeedBytes> raw{};
  if (s.size() != kSeedChars || !decode_nkey(s, raw.data(), raw.size())) return false;
  // The seed prefix (18 << 3) and the user prefix, packed into the first two bytes.
  return (raw[0] & 0xf8) == kSeedPrefix && static_cast<std::uint8_t>(((raw[0] & 0x07) << 5) | (raw[1] >> 3)) == kNkeyUserPrefix;
}

Result<std::string> find_user_seed(std::string_view text, const std::string& source) {
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    std::size_t end = i;
    while (end < text.size() && !std::isspace(static_cast<unsigned char>(text[end]))) ++end;
    const std::string_view word = text.substr(i, end - i);
    if (is_valid_user_seed(word)) return std::string(word);
    i = end;
  }
  return invalid(source, "nkey_seed_file", "holds no user nkey seed (a word of 58 base32 characters starting with \"SU\", CRC checked)");
}

Result<SubjectPermissions> permissions_for(std::string_view user, const std::vector<std::string>& rooms) {
  if (!schema::is_valid_channel_name(user)) {
    return invalid("permissions", "user", "\"" + printable_subject(user) + "\" is not 1-64 of [A-Za-z0-9_-]");
  }
  if (rooms.empty()) return invalid("permissions", "rooms", "expected at least one room (an empty allow list would allow everything)");
  SubjectPermissions p;
  std::set<std::string_view> seen;
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    const std::string& room = rooms[i];
    if (!schema::is_valid_channel_name(room)) {
      return invalid("permissions", indexed("rooms", i), "\"" + printable_subject(room) + "\" is not 1-64 of [A-Za-z0-9_-]");
    }
    if (!seen.insert(room).second) continue;
    const std::string self(user);
    p.publish.push_back(room_subject(room, self + ".>"));
    p.publish.push_back(room_subject(room, kWhoToken));
    p.publish.push_back(room_subject(room, std::string("*.") + std::string(kAssetToken) + ".>"));
    p.subscribe.push_back(room_subject(room, "*.*"));
    p.subscribe.push_back(room_subject(room, kWhoToken));
    p.subscribe.push_back(room_subject(room, self + "." + std::string(kAssetToken) + ".>"));
  }
  p.subscribe.emplace_back(kInboxPattern);
  return p;
}

Status validate_auth_config(const AuthConfig& config) {
  if (config.users.empty() && !config.tls) {
    return invalid(kConfigSource, "users", "expected at least one user (or a tls block for TLS without authentication)");
  }
  std::set<std::string_view> names, nkeys;
  for (std::size_t i = 0; i < config.users.size(); ++i) {
    const UserGrant& u = config.users[i];
    const std::string at = indexed("users", i);
    if (!schema::is_valid_channel_name(u.user)) {
      return invalid(kConfigSource, at + ".user", "\"" + printable_subject(u.user) + "\" is not 1-64 of [A-Za-z0-9_-]");
    }
    if (!names.insert(u.user).second) return invalid(kConfigSource, at + ".user", "user \"" + u.user + "\" is listed twice");
    if (u.password.empty() == u.nkey_public.empty()) {
      return invalid(kConfigSource, at + ".password", "user \"" + u.user + "\": expected exactly one of password and nkey_public");
    }
    if (!u.password.empty() && !is_safe_nats_credential(u.password)) {
      return invalid(kConfigSource, at + ".password",
                     "user \"" + u.user + "\": expected 1-" + std::to_string(kMaxCredentialBytes) +
                         " printable ASCII characters other than '\"' and '\\' (libnats cannot send others)");
    }
    if (!u.nkey_public.empty()) {
      if (!is_valid_user_nkey(u.nkey_public)) {
        return invalid(kConfigSource, at + ".nkey_public",
                       "\"" + printable_subject(u.nkey_public) + "\" is not a user nkey (56 base32 characters starting with 'U', CRC checked)");
      }
      if (!nkeys.insert(u.nkey_public).second) return invalid(kConfigSource, at + ".nkey_public", "this nkey is listed twice");
    }
    if (u.rooms.empty()) return invalid(kConfigSource, at + ".rooms", "user \"" + u.user + "\": expected at least one room");
    if (Result<SubjectPermissions> p = permissions_for(u.user, u.rooms); !p) {
      return invalid(kConfigSource, at + "." + p.error().field(), p.error().what());
    }
  }
  if (config.tls) return check_tls(*config.tls);
  return Ok{};
}

Result<std::string> format_nats_auth_config(const AuthConfig& config) {
  if (Status s = validate_auth_config(config); !s) return s.error();
  std::string out = "# Written by avateer::net::format_nats_auth_config (net/security.h).\n";
  if (!config.users.empty()) {
    out += "authorization {\n  users = [\n";
    for (const UserGrant& u : config.users) append_user(out, u, permissions_for(u.user, u.rooms).value());
    out += "  ]\n}\n";
  }
  if (config.tls) {
    const TlsFiles& t = *config.tls;
    out += "tls {\n";
    out += "  cert_file: " + quote_nats_config_string(t.cert_file.string()) + "\n";
    out += "  key_file: " + quote_nats_config_string(t.key_file.string()) + "\n";
    if (!t.ca_file.empty()) out += "  ca_file: " + quote_nats_config_string(t.ca_file.string()) + "\n";
    out += std::string("  verify: ") + (t.verify_clients ? "true" : "false") + "\n";
    const auto ms = t.handshake_timeout.count();
    out += "  timeout: " + std::to_string(ms / 1000) + "." + std::to_string(ms % 1000 / 100) + std::to_string(ms % 100 / 10) +
           std::to_string(ms % 10) + "\n";
    out += "}\n";
  }
  return out;
}

std::string quote_nats_config_string(std::string_view s) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out = "\"";
  out.reserve(s.size() + 2);
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c >= 0x20 && c <= 0x7e) {
          out += ch;
        } else {
          out += "\\x";
          out += kHex[c >> 4];
          out += kHex[c & 15];
        }
    }
  }
  return out + "\"";
}

}  // namespace avateer::net
