// The ground-truth landmark source (landmark_source.h): the iBUG .pts beside each image of a
// folder, found again by the frame's pixels.
#include <algorithm>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>

#include "avateer/data_schema/files.h"
#include "avateer/data_schema/ibug_pts.h"
#include "avateer/tracker/frame_source.h"
#include "avateer/tracker/landmark_source.h"
#include "frame_source_readers.h"

namespace avateer::tracker {
namespace {

// The key of a frame: its size and a hash of its pixels (8-bit BGR, row by row).
std::uint64_t frame_key(const cv::Mat& bgr) {
  std::uint64_t h = std::hash<std::string>{}(std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows));
  for (int r = 0; r < bgr.rows; ++r) {
    const std::string_view row(reinterpret_cast<const char*>(bgr.ptr(r)), static_cast<std::size_t>(bgr.cols) * bgr.elemSize());
    h = h * 1099511628211ULL ^ std::hash<std::string_view>{}(row);
  }
  return h;
}

FaceBox bounds(const Eigen::MatrixX2d& p) {
  const Eigen::RowVector2d lo = p.colwise().minCoeff(), hi = p.colwise().maxCoeff();
  return FaceBox{lo.x(), lo.y(), hi.x() - lo.x(), hi.y() - lo.y()};
}

class PtsSource final : public LandmarkSource {
 public:
  PtsSource(std::filesystem::path folder, std::unordered_map<std::uint64_t, Eigen::MatrixX2d> truth)
      : folder_(std::move(folder)), truth_(std::move(truth)) {}

  Result<std::vector<FaceBox>> detect(const cv::Mat& bgr) override {
    auto t = lookup(bgr);
    if (!t) return t.error();
    if (*t == nullptr) return std::vector<FaceBox>{};  // a frame of no image here: no face
    return std::vector<FaceBox>{bounds(**t)};
  }

  Result<SourceFit> fit(const cv::Mat& bgr, const FaceBox&) override { return fit_frame(bgr); }
  Result<SourceFit> track(const cv::Mat& bgr, const SourceFit&) override { return fit_frame(bgr); }
  std::string name() const override { return "ground truth .pts of " + folder_.string() + " (" + std::to_string(truth_.size()) + " images)"; }
  int dense_count() const override { return 0; }

 private:
  Result<const Eigen::MatrixX2d*> lookup(const cv::Mat& bgr) const {
    if (bgr.type() != CV_8UC3) return Error(ErrorKind::kInvalid, folder_.string(), "image", "expected 8-bit BGR");
    const auto it = truth_.find(frame_key(bgr));
    return it == truth_.end() ? nullptr : &it->second;
  }

  Result<SourceFit> fit_frame(const cv::Mat& bgr) const {
    auto t = lookup(bgr);
    if (!t) return t.error();
    if (*t == nullptr)
      return Error(ErrorKind::kInvalid, folder_.string(), "image", "this frame is none of the folder's images: no ground truth for it");
    SourceFit f;
    f.box = bounds(**t);
    f.points68 = **t;
    f.quality = 1;
    return f;
  }

  std::filesystem::path folder_;
  std::unordered_map<std::uint64_t, Eigen::MatrixX2d> truth_;
};

}  // namespace

Result<std::unique_ptr<LandmarkSource>> pts_landmark_source(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) return Error(ErrorKind::kIo, folder.string(), "", "no such folder");
  std::vector<std::filesystem::path> images;
  std::filesystem::directory_iterator it(folder, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    std::error_code file_ec;  // a vanished or unreadable entry is skipped, as the image folder does
    std::filesystem::path pts = it->path();
    pts.replace_extension(".pts");
    if (it->is_regular_file(file_ec) && is_frame_image_path(it->path()) && std::filesystem::is_regular_file(pts, file_ec))
      images.push_back(it->path());
  }
  if (ec) return Error(ErrorKind::kIo, folder.string(), "", "cannot list the folder: " + ec.message());
  if (images.empty()) return Error(ErrorKind::kInvalid, folder.string(), "", "no image with a .pts beside it (photo.jpg and photo.pts)");
  std::sort(images.begin(), images.end());
  std::unordered_map<std::uint64_t, Eigen::MatrixX2d> truth;
  for (const std::filesystem::path& image : images) {
    std::filesystem::path pts_path = image;
    pts_path.replace_extension(".pts");
    auto pts = schema::read_pts(pts_path);
    if (!pts) return pts.error();  // names the .pts file and the line
    if (pts->rows() != 68)
      return Error(ErrorKind::kInvalid, pts_path.string(), "points", "expected 68 points (300-W order), found " + std::to_string(pts->rows()));
    auto bytes = schema::read_file(image, kMaxImageFileBytes);
    if (!bytes) return bytes.error();
    // Decoded as the image-folder frame source decodes it, so that its frames are found again.
    const cv::Mat bgr = frame_source_detail::decode_image(reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size());
    if (bgr.empty()) return Error(ErrorKind::kParse, image.string(), "", "cannot be decoded");
    truth.emplace(frame_key(bgr), *std::move(pts));  // a duplicate image keeps its first .pts
  }
  return std::unique_ptr<LandmarkSource>(std::make_unique<PtsSource>(folder, std::move(truth)));
}

}  // namespace avateer::tracker
