// avateer/data_schema/files.h — reading and writing whole files, safely.
//
// Every reader in avateer reads its file through read_file(), which refuses files over a size
// limit before reading them; every writer writes through write_file_atomic(), so that a crash or a
// full disk never leaves a half-written file where a good one was: the bytes go to a temporary file
// in the same folder, are flushed to disk, and the temporary file is then renamed over the target.
//
//   auto bytes = read_file("model.avtm", 64 << 20);
//   if (!bytes) return bytes.error();
//   Status s = write_file_atomic("out.avateer.json", text);
//
// Thread safety: free functions; concurrent writes to the same path are last-rename-wins.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/result.h"

namespace avateer::schema {

// The default limit for text formats (JSON, .pts, XML): 256 MiB.
inline constexpr std::size_t kMaxTextFileBytes = std::size_t{256} << 20;

// Reads the whole file. Fails with kIo (cannot open/read; the message says why) or kTooLarge
// (larger than max_bytes, checked before reading).
Result<std::string> read_file(const std::filesystem::path& path, std::size_t max_bytes);

// Writes bytes to path atomically (temporary file in the same folder, fsync, rename). Creates no
// folders. On failure the previous content of path, if any, is untouched.
Status write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

// SHA-256 of bytes, as 64 lowercase hex digits.
std::string sha256_hex(std::span<const std::uint8_t> bytes);
std::string sha256_hex(std::string_view bytes);

// SHA-256 of a file's content (streamed, any size), as 64 lowercase hex digits.
Result<std::string> sha256_file(const std::filesystem::path& path);

// True when the path names an image avateer reads: .jpg .jpeg .png .bmp, in any case.
bool is_image_path(const std::filesystem::path& path);

// True when s is 64 lowercase hex digits.
bool is_sha256_hex(std::string_view s);

}  // namespace avateer::schema
