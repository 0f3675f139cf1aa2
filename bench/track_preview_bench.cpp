// avateer-track's preview (apps/track/preview.h) offscreen (bench_track_preview): TrackPreview::show
// at 1280 x 480 for a 640 x 480 frame with the default template's landmarks and rebuilt face, per
// frame, the GPU finished (read back) after each batch. Moved here from the preview's test, which
// now checks only what the frames show. llvmpipe here: absolute times are this machine's.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/posing.h"
#include "avateer/blendshapes/reconstruct_face.h"
#include "track/preview.h"

namespace {

using namespace avateer;

void BM_TrackPreviewShow(benchmark::State& state) {
  const face::FaceTemplate tmpl = face::generate_default_template();
  auto preview = apps::TrackPreview::open(tmpl, {.offscreen = true});
  if (!preview) {
    state.SkipWithError(preview.error().message().c_str());
    return;
  }
  face::FaceState s;
  s.pose.translation = Eigen::Vector3d(0, 0.02, -0.6);
  s.camera.model = schema::CameraModel::kPinhole;
  s.camera.focal_px = 0.6 * 480 / 0.19 * 0.6;
  s.camera.principal_px = Eigen::Vector2d(320, 240);
  const Eigen::MatrixX2d landmarks = face::pose_face(tmpl, s).value().landmarks;
  const face::ReconstructedFace rebuilt = face::reconstruct_face(landmarks, 640, 480, tmpl).value();
  const cv::Mat image(480, 640, CV_8UC3, cv::Scalar(90, 120, 160));
  const apps::TrackPreviewFrame frame{&image, true, landmarks, &rebuilt, "30 fps  fit 0.91"};
  (void)preview->show(frame);  // warm up: first uploads, shader compiles
  for (auto _ : state) {
    if (auto shown = preview->show(frame); !shown) {
      state.SkipWithError(shown.error().message().c_str());
      return;
    }
  }
  (void)preview->read_pixels();  // the GPU has finished every frame counted
  state.counters["landmarks"] = static_cast<double>(tmpl.vertex_count());
}
BENCHMARK(BM_TrackPreviewShow)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
