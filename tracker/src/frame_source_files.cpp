// The readers of stored frames: a folder of images, and the textures of a recording.
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/recording.h"
#include "avateer/data_schema/wire.h"
#include "frame_source_readers.h"

namespace avateer::tracker::frame_source_detail {

cv::Mat decode_image(const std::uint8_t* bytes, std::size_t size) {
  if (size == 0 || size > static_cast<std::size_t>(INT32_MAX)) return {};
  try {
    // IMREAD_COLOR: 3-channel BGR, 8-bit, grey and alpha converted (and EXIF orientation applied).
    const cv::Mat buffer(1, static_cast<int>(size), CV_8U, const_cast<std::uint8_t*>(bytes));
    return cv::imdecode(buffer, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    return {};  // the callers report it as undecodable, naming the file
  }
}

namespace {

std::int64_t period_time_ns(std::int64_t index, double fps) {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(index) * 1e9 / fps));
}

// ---- a folder of images ----------------------------------------------------------------------

class ImageFolderReader final : public FrameReader {
 public:
  ImageFolderReader(std::vector<std::filesystem::path> files, double fps) : files_(std::move(files)), fps_(fps) {}

  Result<std::optional<RawFrame>> read(std::int64_t index) override {
    if (next_ >= files_.size()) return std::optional<RawFrame>();
    const std::filesystem::path& file = files_[next_];
    Result<std::string> bytes = schema::read_file(file, kMaxImageFileBytes);
    if (!bytes) return bytes.error();  // names the file (kIo, or kTooLarge)
    RawFrame f;
    f.image = decode_image(reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size());
    if (f.image.empty()) {
      return Error(ErrorKind::kParse, file.string(), "",
                   "image " + std::to_string(index) +
                       " of the folder cannot be decoded (damaged, truncated, or a format this "
                       "OpenCV build does not read)");
    }
    f.capture_time_ns = period_time_ns(index, fps_);
    ++next_;
    return std::optional<RawFrame>(std::move(f));
  }

 private:
  std::vector<std::filesystem::path> files_;  // sorted by file name
  double fps_;
  std::size_t next_ = 0;
};

// ---- the textures of a recording -------------------------------------------------------------

// The <user> of a texture subject avateer.<room>.<user>.texture, or nullopt for any other.
std::optional<std::string_view> texture_subject_user(std::string_view subject) {
  std::vector<std::string_view> tokens;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = subject.find('.', start);
    tokens.push_back(subject.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start));
    if (dot == std::string_view::npos || tokens.size() > 4) break;
    start = dot + 1;
  }
  if (tokens.size() != 4 || tokens[0] != "avateer" || tokens[3] != schema::to_string(schema::StreamKind::kTexture)) return std::nullopt;
  if (tokens[1].empty() || tokens[2].empty()) return std::nullopt;
  return tokens[2];
}

class ReplayReader final : public FrameReader {
 public:
  ReplayReader(std::string path, std::vector<schema::RecordedMessage> messages, std::vector<std::size_t> message_index)
      : path_(std::move(path)), messages_(std::move(messages)), message_index_(std::move(message_index)) {}

  Result<std::optional<RawFrame>> read(std::int64_t index) override {
    if (next_ >= messages_.size()) return std::optional<RawFrame>();
    schema::RecordedMessage& m = messages_[next_];
    const std::string field = "messages[" + std::to_string(message_index_[next_]) + "]";
    Result<schema::TextureFrame> texture = schema::decode_texture_frame(m.payload, m.subject);
    if (!texture) {
      return Error(texture.error().kind(), path_, field, "texture " + std::to_string(index) + ": " + texture.error().message());
    }
    RawFrame f;
    f.image = decode_image(texture->jpeg.data(), texture->jpeg.size());
    if (f.image.empty()) {
      return Error(ErrorKind::kParse, path_, field + ".jpeg",
                   "texture " + std::to_string(index) + " (" + m.subject + "): a damaged JPEG (OpenCV cannot decode its " +
                       std::to_string(texture->jpeg.size()) + " bytes)");
    }
    f.capture_time_ns = m.time_offset_ns;
    std::vector<std::uint8_t>().swap(m.payload);  // a frame given out is not needed again
    ++next_;
    return std::optional<RawFrame>(std::move(f));
  }

 private:
  std::string path_;
  std::vector<schema::RecordedMessage> messages_;  // the texture messages only, in recorded order
  std::vector<std::size_t> message_index_;         // each one's index in the recording
  std::size_t next_ = 0;
};

}  // namespace

Result<OpenedReader> open_image_folder(const SourceSpec& spec) {
  const std::string folder = spec.path.string();
  std::error_code ec;
  if (!std::filesystem::exists(spec.path, ec)) return Error(ErrorKind::kIo, folder, "", "no such folder");
  if (!std::filesystem::is_directory(spec.path, ec))
    return Error(ErrorKind::kIo, folder, "", "not a folder (an image folder source reads a folder of images)");
  std::vector<std::filesystem::path> files;
  std::size_t skipped = 0;
  std::filesystem::directory_iterator it(spec.path, ec), end;
  if (ec) return Error(ErrorKind::kIo, folder, "", "cannot list the folder: " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    std::error_code type_ec;
    if (it->is_regular_file(type_ec) && is_frame_image_path(it->path())) {
      files.push_back(it->path());
    } else {
      ++skipped;
    }
  }
  if (ec) return Error(ErrorKind::kIo, folder, "", "cannot list the folder: " + ec.message());
  if (files.empty()) {
    return Error(ErrorKind::kIo, folder, "",
                 "no images in this folder (looked for .jpg .jpeg .png .bmp .ppm .pgm .tif .tiff .webp files; " + std::to_string(skipped) +
                     " other entries skipped)");
  }
  std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) { return a.filename().string() < b.filename().string(); });
  SourceInfo info;
  info.kind = SourceSpec::Kind::kImages;
  info.name = "images " + folder;
  info.live = false;
  info.fps = spec.fps > 0 ? spec.fps : kDefaultImageFolderFps;
  info.frame_count = static_cast<std::int64_t>(files.size());
  return OpenedReader{std::make_unique<ImageFolderReader>(std::move(files), info.fps), std::move(info)};
}

Result<OpenedReader> open_replay(const SourceSpec& spec) {
  const std::string path = spec.path.string();
  Result<schema::Recording> recording = schema::read_recording(spec.path);
  if (!recording) return recording.error();
  std::vector<schema::RecordedMessage> textures;
  std::vector<std::size_t> message_index;
  std::map<std::string, std::size_t, std::less<>> users;  // every user with textures, for the message below
  std::vector<schema::RecordedMessage>& messages = recording->messages;
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const std::optional<std::string_view> user = texture_subject_user(messages[i].subject);
    if (!user) continue;
    ++users[std::string(*user)];
    if (!spec.user.empty() && *user != spec.user) continue;
    textures.push_back(std::move(messages[i]));
    message_index.push_back(i);
  }
  if (spec.user.empty() && users.size() > 1) {
    // Several people's textures interleaved would make one stream that jumps between faces.
    std::string what = "holds textures from " + std::to_string(users.size()) + " users; choose one (--user):";
    for (const auto& [u, n] : users) what += " " + u + " (" + std::to_string(n) + ")";
    return Error(ErrorKind::kInvalid, path, "user", what);
  }
  if (textures.empty()) {
    std::string what = "no texture messages (subjects avateer.<room>.<user>.texture) among its " + std::to_string(messages.size()) + " messages";
    if (!spec.user.empty()) {
      what = "no texture messages from user '" + spec.user + "' among its " + std::to_string(messages.size()) + " messages";
      if (!users.empty()) {
        what += " (textures from:";
        for (const auto& [u, n] : users) what += " " + u + " (" + std::to_string(n) + ")";
        what += ")";
      }
    }
    return Error(ErrorKind::kInvalid, path, "", what);
  }
  SourceInfo info;
  info.kind = SourceSpec::Kind::kReplay;
  info.name = "replay " + path + (spec.user.empty() ? "" : " user " + spec.user);
  info.live = false;
  info.frame_count = static_cast<std::int64_t>(textures.size());
  const std::int64_t span = textures.back().time_offset_ns - textures.front().time_offset_ns;
  info.fps = textures.size() >= 2 && span > 0 ? static_cast<double>(textures.size() - 1) * 1e9 / static_cast<double>(span) : 0;
  return OpenedReader{std::make_unique<ReplayReader>(path, std::move(textures), std::move(message_index)), std::move(info)};
}

}  // namespace avateer::tracker::frame_source_detail
