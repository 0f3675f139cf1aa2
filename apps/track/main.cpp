// avateer-track: the live face capturer. Frames in (a camera, a video, a folder of images, or a
// recording's textures), landmarks, head pose and expression weights out on the user's channel.
//   avateer-track (--camera N|PATH | --video FILE | --images DIR | --replay FILE)
//                 [--model MODEL] [--template T] --user U --room R
//                 [--nats URL | --offline] [--preview] [--screenshot PNG] [--record FILE]
//                 [--dump-landmarks FILE] [--no-filter] [--min-cutoff HZ] [--beta B] [--no-stabilise]
//                 [--texture-hz HZ] [--weight NAME=VALUE ...] [--max-frames N]
//                 [--search-stride K] [--search-iterations N] [--tracking-start-stage K]
//   avateer-track --print-model-path
// Without --model it uses the trained model at the documented path when there is one
// (tracker/model_path.h: $AVATEER_FACE_MODEL, else $XDG_DATA_HOME or ~/.local/share
// /avateer/face.avtm), else the embedded default: dlib's 68-point predictor, densified by the
// template's fit; it prints which. Without --nats a private nats-server is started (and stopped at the end);
// --offline publishes nothing and runs as fast as it can; publishing, a file source (video, images,
// replay) plays at its own pace, its frames stamped with this machine's clock at the start + their
// time in the file (FaceFrame media_time_ns, wire.md). At the end it prints the frames, fps, fit time (mean, p99), and
// the losses and re-detections.
#include <CLI/CLI.hpp>

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include "avateer/blendshapes/reconstruct_face.h"
#include "avateer/net/client.h"
#include "avateer/net/server.h"
#include "avateer/tracker/face_publisher.h"
#include "avateer/tracker/face_tracker.h"
#include "avateer/tracker/frame_source.h"
#include "avateer/tracker/model_path.h"
#include "avateer/tracker/track_metrics.h"
#include "common/cli.h"
#include "common/template_arg.h"
#include "track/dump.h"
#include "track/preview.h"

using namespace avateer;

namespace {

using avateer::apps::fail;
using avateer::apps::install_stop_signals;
using avateer::apps::stop_requested;

Result<schema::NamedWeight> parse_weight(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return Error(ErrorKind::kInvalid, "--weight", text, "expected NAME=VALUE");
  schema::NamedWeight w{text.substr(0, eq), 0};
  try {
    std::size_t used = 0;
    w.value = std::stof(text.substr(eq + 1), &used);
    if (used != text.size() - eq - 1) throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    return Error(ErrorKind::kInvalid, "--weight", text, "the value is not a number");
  }
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avateer-track: live face capture: landmarks, head pose and expression weights on the user's channel"};
  std::string camera, video, images, replay, model, template_arg = "default", user, room, nats_url, record, dump, screenshot;
  bool offline = false, preview = false, no_filter = false, quiet = false;
  tracker::TrackerOptions topt;
  tracker::PublisherOptions popt;
  std::vector<std::string> weights;
  long long max_frames = 0;
  auto* inputs = app.add_option_group("input", "exactly one frame source");
  inputs->add_option("--camera", camera, "A camera: an index (0 = /dev/video0) or a V4L2 device path");
  inputs->add_option("--video", video, "A video file");
  inputs->add_option("--images", images, "A folder of images, in file-name order");
  inputs->add_option("--replay", replay, "A recording (avateer-net record, --record): its texture frames");
  inputs->require_option(1);
  std::string replay_user;
  app.add_option("--replay-user", replay_user, "With --replay: whose textures (needed when the recording holds several users')");
  app.add_option("--model", model,
                 "The landmark source: a trained avateer model FILE (avateer-train), dlib[:PREDICTOR] (dlib's 68 points + the template fit) or "
                 "pts:DIR (the .pts beside each image of --images DIR: ground truth); default: the model at the default path "
                 "(--print-model-path) if present, else dlib");
  app.add_flag_callback(
      "--print-model-path",
      [] {
        const std::filesystem::path p = tracker::default_face_model_path();
        if (p.empty()) {
          std::cerr << "avateer-track: no default model path: set AVATEER_FACE_MODEL or HOME\n";
          throw CLI::RuntimeError(1);
        }
        std::cout << p.string() << "\n";
        throw CLI::Success();
      },
      "Print the path where a model is used without --model (tracker/model_path.h; the file need not exist), and exit");
  app.add_option("--template", template_arg, "The face template (manifest or mesh, or \"default\")");
  app.add_option("--user", user, "Your user name (the channel avateer.<room>.<user>.face)");
  app.add_option("--room", room, "The room");
  app.add_option("--nats", nats_url, "A NATS server URL; default: a private nats-server for this run");
  app.add_flag("--offline", offline, "Publish nothing (still records and dumps)");
  app.add_flag("--preview", preview, "A preview window: the frame with the landmarks, and the face rebuilt by Algorithm 2");
  app.add_option("--screenshot", screenshot, "Save the preview of the last frame as an image (drawn offscreen without --preview)");
  app.add_option("--record", record, "Write everything published to this recording (net format)");
  app.add_option("--dump-landmarks", dump, "Write one line per frame: frame found x0 y0 ... x67 y67 (published, 0-based px)");
  app.add_flag("--no-filter", no_filter, "Turn the One Euro filter off");
  app.add_option("--min-cutoff", topt.filter.min_cutoff_hz, "One Euro per landmark: the cutoff of a still face, Hz")->capture_default_str();
  app.add_option("--beta", topt.filter.beta, "One Euro per landmark: cutoff increase per IOD/s of speed")->capture_default_str();
  app.add_option("--d-cutoff", topt.filter.derivative_cutoff_hz, "One Euro: the speed estimate's cutoff, Hz")->capture_default_str();
  app.add_option("--head-min-cutoff", topt.head_filter.min_cutoff_hz, "One Euro on the head's 2D similarity: still cutoff, Hz")
      ->capture_default_str();
  app.add_option("--head-beta", topt.head_filter.beta, "One Euro on the head's 2D similarity: cutoff increase per IOD/s")->capture_default_str();
  bool no_stabilise = false;
  app.add_flag("--no-stabilise", no_stabilise, "Filter each landmark as it is (no separate head filter)");
  app.add_option("--texture-hz", popt.texture_hz, "TextureFrames (JPEG) per second of capture time; 0: none")->capture_default_str();
  app.add_option("--jpeg-quality", popt.jpeg_quality, "JPEG quality of the TextureFrames")->check(CLI::Range(1, 100))->capture_default_str();
  app.add_option("--weight", weights, "A runtime morph weight carried in every FaceFrame (caricature), NAME=VALUE; repeatable");
  app.add_option("--max-frames", max_frames, "Stop after this many frames (0: the whole source)");
  app.add_flag("--quiet", quiet, "Only the summary");
  asm_core::SearchOptions search = tracker::live_search_options();
  app.add_option("--search-stride", search.search_stride, "With --model: search every k-th landmark (plus the 68), the shape model places the rest")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--search-iterations", search.max_iterations, "With --model: search iterations per pyramid level")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option(
         "--tracking-start-stage", search.tracking_start_stage,
         "With a regression-cascade --model: the first stage run when tracking from the previous frame's shape (the stages before it are skipped)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  if (!offline && (user.empty() || room.empty()))
    return fail(Error(ErrorKind::kInvalid, "avateer-track", "--user/--room", "both are needed to publish (or --offline)"));
  if (user.empty()) user = "me";
  if (room.empty()) room = "local";
  topt.filter_enabled = !no_filter;
  topt.stabilise = !no_stabilise;
  for (const std::string& w : weights) {
    auto parsed = parse_weight(w);
    if (!parsed) return fail(parsed.error());
    topt.extra_weights.push_back(*parsed);
  }

  // The frame source.
  tracker::SourceSpec spec;
  if (!camera.empty()) {
    auto c = tracker::parse_camera_device(camera);
    if (!c) return fail(c.error());
    spec = *c;
  } else if (!video.empty()) {
    spec.kind = tracker::SourceSpec::Kind::kVideo;
    spec.path = video;
  } else if (!images.empty()) {
    spec.kind = tracker::SourceSpec::Kind::kImages;
    spec.path = images;
  } else {
    spec.kind = tracker::SourceSpec::Kind::kReplay;
    spec.path = replay;
    spec.user = replay_user;
  }
  auto frames = tracker::FrameSource::open(spec);
  if (!frames) return fail(frames.error());

  auto tmpl = apps::load_template_arg(template_arg);
  if (!tmpl) return fail(tmpl.error());
  // Without --model: the trained model at the documented path when there is one (model_path.h),
  // else the embedded default. Say which.
  auto landmarks = tracker::parse_landmark_spec(model);
  if (!landmarks) return fail(landmarks.error());
  if (!landmarks->chosen_because.empty()) std::cerr << "avateer-track: " << landmarks->chosen_because << "\n";
  auto source = tracker::open_landmark_source(*landmarks, search);
  if (!source) return fail(source.error());
  const std::string source_name = (*source)->name();
  auto tracker_ = tracker::FaceTracker::create(std::move(source).value(), *tmpl, topt);
  if (!tracker_) return fail(tracker_.error());

  // The network: --nats, a private server, or nothing.
  std::optional<net::LocalServer> server;
  std::optional<net::Client> client;
  if (!offline) {
    std::string url = nats_url;
    if (url.empty()) {
      auto s = net::LocalServer::start();
      if (!s) return fail(s.error());
      url = s->url();
      server.emplace(std::move(s).value());
    }
    auto c = net::Client::connect(url);
    if (!c) return fail(c.error());
    client.emplace(std::move(c).value());
  }
  popt.user = user;
  popt.room = room;
  popt.media_times = spec.kind != tracker::SourceSpec::Kind::kCamera;  // a file's own times: sent as start + media time
  if (!record.empty()) popt.record = record;
  auto publisher = tracker::FacePublisher::start(client ? &*client : nullptr, *tmpl, popt);
  if (!publisher) return fail(publisher.error());

  std::optional<apps::LandmarkDump> dumper;
  if (!dump.empty()) {
    auto d = apps::LandmarkDump::create(dump);
    if (!d) return fail(d.error());
    dumper.emplace(std::move(d).value());
  }
  std::optional<apps::TrackPreview> window;
  if (preview || !screenshot.empty()) {
    apps::TrackPreviewOptions wo;
    wo.offscreen = !preview;
    auto w = apps::TrackPreview::open(*tmpl, wo);
    if (!w) return fail(w.error());
    window.emplace(std::move(w).value());
  }

  if (!quiet) {
    std::cerr << "avateer-track: " << frames->info().name << "; landmarks: " << source_name << "; template " << tmpl->manifest.id;
    if (!offline) std::cerr << "; publishing on avateer." << room << "." << user << ".face via " << client->connected_url();
    std::cerr << "\n";
  }
  install_stop_signals();

  const auto start = std::chrono::steady_clock::now();
  const bool pace = !offline && !frames->info().live;
  std::optional<Error> source_error, run_error;  // the source broke; something else broke
  std::int64_t processed = 0;
  auto last_report = start;
  while (!stop_requested().load() && (max_frames <= 0 || processed < max_frames)) {
    auto next = frames->next();
    if (!next) {
      source_error = next.error();
      break;
    }
    if (!*next) break;
    const tracker::Frame& frame = **next;
    // A file's frames are published at their own pace (their times are sent as start + media
    // time, face_publisher.h); offline runs as fast as it can, and a camera paces itself.
    if (pace) {
      std::this_thread::sleep_until(start + std::chrono::nanoseconds(frame.capture_time_ns));
      if (stop_requested().load()) break;
    }
    auto face = tracker_->step(frame);
    if (!face) {
      run_error = face.error();
      break;
    }
    if (Status s = publisher->publish(*face, frame.image); !s) {
      run_error = s.error();
      break;
    }
    if (dumper) {
      if (Status s = dumper->write(*face); !s) {
        run_error = s.error();
        break;
      }
    }
    if (window) {
      std::optional<face::ReconstructedFace> rebuilt;
      if (face->found) {
        auto r = face::reconstruct_face(face->landmarks, face->width, face->height, *tmpl);
        if (r) rebuilt = std::move(r).value();
      }
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      char status[160];
      std::snprintf(status, sizeof status, "frame %lld  %s  quality %.2f  %.1f fps", static_cast<long long>(frame.index),
                    face->found ? "found" : "no face", face->quality, secs > 0 ? (processed + 1) / secs : 0.0);
      auto open = window->show({&frame.image, face->found, face->landmarks, rebuilt ? &*rebuilt : nullptr, status});
      if (!open) {
        run_error = open.error();
        break;
      }
      if (!*open) break;
    }
    ++processed;
    if (!quiet && std::chrono::steady_clock::now() - last_report > std::chrono::seconds(5)) {
      last_report = std::chrono::steady_clock::now();
      std::cerr << "avateer-track: " << processed << " frames\n";
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Whatever ended the run, the outputs are finished (the dump renamed into place, the recording
  // closed), then the summary is printed, then the error.
  if (window && !screenshot.empty() && !run_error) {
    auto pixels = window->read_pixels();
    if (!pixels) return fail(pixels.error());
    bool written = false;
    try {
      written = cv::imwrite(screenshot, *pixels);
    } catch (const cv::Exception&) {
    }
    if (!written) return fail(Error(ErrorKind::kIo, screenshot, "", "cannot write the screenshot"));
  }
  if (dumper) {
    if (Status s = dumper->finish(); !s && !run_error) run_error = s.error();
  }
  auto done = publisher->finish();
  if (!done && !run_error) run_error = done.error();

  const tracker::TrackerStats& st = tracker_->stats();
  const tracker::TimeSummary fit = tracker::summarize_times(st.fit_ms);
  std::printf("frames %lld  found %lld  fps %.1f  fit %.2f ms mean  %.2f ms p99  losses %lld  re-detections %lld  no-face %lld\n",
              static_cast<long long>(st.frames), static_cast<long long>(st.found), seconds > 0 ? st.frames / seconds : 0.0, fit.mean_ms, fit.p99_ms,
              static_cast<long long>(st.losses), static_cast<long long>(st.redetections), static_cast<long long>(st.not_found));
  if (!quiet && done) {
    std::printf("published %llu face frames, %llu texture frames, %llu bytes%s; %llu refused by the connection\n",
                static_cast<unsigned long long>(done->face_frames), static_cast<unsigned long long>(done->texture_frames),
                static_cast<unsigned long long>(done->bytes), offline ? " (offline: not sent)" : "",
                static_cast<unsigned long long>(done->publish_failed));
  }
  std::fflush(stdout);
  if (run_error) return fail(*run_error);
  if (source_error) {
    std::cerr << "avateer-track: the source ended with an error after " << processed << " frames: " << source_error->message() << "\n";
    return 2;
  }
  return 0;
}
