// The CED plot (evaluation.h): staircase curves drawn with OpenCV, written as PNG atomically.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "avateer/trainer/evaluation.h"

namespace avateer::trainer {

namespace {

// Distinct BGR colours, in legend order: blue, red, green, orange, purple, brown, pink, grey.
constexpr std::array<std::array<int, 3>, kCedMaxCurves> kPalette = {
    {{180, 119, 31}, {40, 39, 214}, {44, 160, 44}, {14, 127, 255}, {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}}};

constexpr int kMarginLeft = 64;
constexpr int kMarginRight = 20;
constexpr int kMarginTop = 36;
constexpr int kMarginBottom = 52;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.45;

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "draw_ced", field, what); }

cv::Scalar colour(std::size_t i) {
  const auto& c = kPalette[i];
  return cv::Scalar(c[0], c[1], c[2]);
}

std::string tick_label(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void put_centred(cv::Mat& img, const std::string& text, cv::Point centre_bottom, double scale) {
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::putText(img, text, {centre_bottom.x - sz.width / 2, centre_bottom.y}, kFont, scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

}  // namespace

Result<cv::Mat> draw_ced(const std::vector<CedCurve>& curves, const CedPlotOptions& o) {
  if (o.width < 240 || o.width > 8192) return invalid("options.width", "expected 240 .. 8192, found " + std::to_string(o.width));
  if (o.height < 180 || o.height > 8192) return invalid("options.height", "expected 180 .. 8192, found " + std::to_string(o.height));
  if (!(o.max_nme > 0) || !std::isfinite(o.max_nme)) return invalid("options.max_nme", "expected a finite value > 0");
  if (curves.empty()) return invalid("curves", "no curve to draw");
  if (curves.size() > kCedMaxCurves) {
    return invalid("curves", "at most " + std::to_string(kCedMaxCurves) + " curves, found " + std::to_string(curves.size()));
  }
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const std::string field = "curves[" + std::to_string(c) + "]";
    if (curves[c].nme.empty()) return invalid(field, "curve '" + curves[c].name + "' has no face");
    for (const auto& v : curves[c].nme) {
      if (v && !std::isfinite(*v)) return invalid(field, "curve '" + curves[c].name + "' has a non-finite NME");
    }
  }

  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int x0 = kMarginLeft, x1 = o.width - kMarginRight, y0 = o.height - kMarginBottom, y1 = kMarginTop;
  auto px = [&](double nme) { return x0 + static_cast<int>(std::lround(std::clamp(nme / o.max_nme, 0.0, 1.0) * (x1 - x0))); };
  auto py = [&](double proportion) { return y0 - static_cast<int>(std::lround(std::clamp(proportion, 0.0, 1.0) * (y0 - y1))); };

  // Grid, ticks and labels: one tick per percent (labels thinned when crowded), one per 0.1.
  const int x_ticks = std::max(1, static_cast<int>(std::floor(o.max_nme)));
  const int label_every = std::max(1, x_ticks / 10);
  const cv::Scalar grid(225, 225, 225), axis(0, 0, 0);
  for (int t = 0; t <= x_ticks; ++t) {
    const int x = px(t);
    cv::line(img, {x, y0}, {x, y1}, grid, 1);
    cv::line(img, {x, y0}, {x, y0 + 4}, axis, 1);
    if (t % label_every == 0) put_centred(img, tick_label(t, 0), {x, y0 + 18}, kFontScale);
  }
  for (int t = 0; t <= 10; ++t) {
    const int y = py(t / 10.0);
    cv::line(img, {x0, y}, {x1, y}, grid, 1);
    cv::line(img, {x0 - 4, y}, {x0, y}, axis, 1);
    if (t % 2 == 0) {
      const std::string label = tick_label(t / 10.0, 1);
      int baseline = 0;
      const cv::Size sz = cv::getTextSize(label, kFont, kFontScale, 1, &baseline);
      cv::putText(img, label, {x0 - 8 - sz.width, y + sz.height / 2}, kFont, kFontScale, axis, 1, cv::LINE_AA);
    }
  }
  cv::rectangle(img, {x0, y1}, {x1, y0}, axis, 1);
  put_centred(img, "NME (% of inter-ocular distance)", {(x0 + x1) / 2, o.height - 12}, 0.5);
  {
    // The y label, written horizontally and rotated into place.
    const std::string label = "proportion of faces";
    int baseline = 0;
    const cv::Size sz = cv::getTextSize(label, kFont, 0.5, 1, &baseline);
    cv::Mat strip(sz.height + baseline + 4, sz.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(strip, label, {2, sz.height + 1}, kFont, 0.5, axis, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int top = std::max(0, (y0 + y1) / 2 - rotated.rows / 2);
    if (rotated.cols <= x0 && top + rotated.rows <= img.rows) rotated.copyTo(img(cv::Rect(2, top, rotated.cols, rotated.rows)));
  }
  if (!o.title.empty()) put_centred(img, o.title, {(x0 + x1) / 2, y1 - 12}, 0.55);

  // The curves: CED is a right-continuous staircase rising by 1/n at each face's NME.
  std::vector<std::vector<cv::Point>> lines;
  for (std::size_t c = 0; c < curves.size(); ++c) {
    std::vector<double> e;
    for (const auto& v : curves[c].nme) {
      if (v) e.push_back(std::max(0.0, *v));
    }
    std::sort(e.begin(), e.end());
    const double n = static_cast<double>(curves[c].nme.size());
    std::vector<cv::Point> pts{{px(0), py(0)}};
    for (std::size_t i = 0; i < e.size() && e[i] <= o.max_nme; ++i) {
      pts.push_back({px(e[i]), pts.back().y});
      pts.push_back({px(e[i]), py(static_cast<double>(i + 1) / n)});
    }
    pts.push_back({px(o.max_nme), pts.back().y});
    cv::polylines(img, pts, false, colour(c), 2, cv::LINE_AA);
    lines.push_back(std::move(pts));
  }

  // Legend: in the corner of the axes that hides the least of the curves (top left first, where
  // CED curves are usually low; then bottom right, bottom left, top right).
  int text_w = 0, text_h = 0;
  for (const CedCurve& c : curves) {
    int baseline = 0;
    const cv::Size sz = cv::getTextSize(c.name, kFont, kFontScale, 1, &baseline);
    text_w = std::max(text_w, sz.width);
    text_h = std::max(text_h, sz.height + baseline);
  }
  const int row = text_h + 6, swatch = 22;
  const int box_w = std::min(x1 - x0 - 16, swatch + 14 + text_w), box_h = row * static_cast<int>(curves.size()) + 8;
  const cv::Rect corners[] = {{x0 + 8, y1 + 8, box_w, box_h},
                              {x1 - 8 - box_w, y0 - 8 - box_h, box_w, box_h},
                              {x0 + 8, y0 - 8 - box_h, box_w, box_h},
                              {x1 - 8 - box_w, y1 + 8, box_w, box_h}};
  cv::Rect box = corners[0];
  double least = -1;
  for (const cv::Rect& r : corners) {
    double hidden = 0;  // the curves' pixels inside r
    for (const auto& pts : lines) {
      for (std::size_t i = 1; i < pts.size(); ++i) {
        cv::LineIterator it(pts[i - 1], pts[i]);
        for (int k = 0; k < it.count; ++k, ++it) hidden += r.contains(it.pos());
      }
    }
    if (least < 0 || hidden < least) least = hidden, box = r;
  }
  cv::rectangle(img, box, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, box, cv::Scalar(160, 160, 160), 1);
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const int y = box.y + 4 + row * static_cast<int>(c) + row / 2;
    cv::line(img, {box.x + 6, y}, {box.x + 6 + swatch, y}, colour(c), 2, cv::LINE_AA);
    cv::putText(img, curves[c].name, {box.x + 12 + swatch, y + text_h / 3}, kFont, kFontScale, axis, 1, cv::LINE_AA);
  }
  return img;
}

Status write_ced_png(const std::filesystem::path& path, const std::vector<CedCurve>& curves, const CedPlotOptions& options) {
  Result<cv::Mat> img = draw_ced(curves, options);
  if (!img) return img.error();
  std::filesystem::path tmp = path;
  tmp.replace_filename("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()) + ".png");
  bool written = false;
  std::string why;
  try {
    written = cv::imwrite(tmp.string(), *img);
  } catch (const cv::Exception& e) {
    why = std::string(": ") + e.what();
  }
  std::error_code ec;
  if (!written) {
    std::filesystem::remove(tmp, ec);
    return Error(ErrorKind::kIo, path.string(), "", "cannot write the PNG (temporary file " + tmp.string() + ")" + why);
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    return Error(ErrorKind::kIo, path.string(), "", "cannot rename " + tmp.string() + " over it: " + ec.message());
  }
  return Ok{};
}

}  // namespace avateer::trainer
