// Writes the seed corpus of every fuzzer into fuzz/corpus/<target>/ from the test fixtures, plus a
// few malformed variants. Run by hand after a format changes; the files are committed.
//   build/fuzz/write_seed_corpus fuzz/corpus
#include <cstdio>
#include <filesystem>
#include <string>

#include "../tests/data-schema/fixtures.h"
#include "avateer/data_schema/dlib_xml.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/ibug_pts.h"

namespace fs = std::filesystem;
using namespace avateer::schema;

namespace {

int written = 0;

void put(const fs::path& dir, const std::string& name, std::string_view bytes) {
  fs::create_directories(dir);
  if (!write_file_atomic(dir / name, bytes)) std::fprintf(stderr, "cannot write %s\n", (dir / name).c_str());
  ++written;
}
void put(const fs::path& dir, const std::string& name, const std::vector<std::uint8_t>& bytes) {
  put(dir, name, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_seed_corpus CORPUS_ROOT\n");
    return 2;
  }
  const fs::path root(argv[1]);

  Eigen::MatrixX2d p68(68, 2);
  for (int i = 0; i < 68; ++i) p68.row(i) << 100 + 2.5 * i, 300 - 1.25 * i;
  put(root / "pts", "68.pts", format_pts(p68).value());
  put(root / "pts", "crlf.pts", std::string("version: 1.0\r\nn_points: 2\r\n{\r\n1.5 2.5\r\n3 4\r\n}\r\n"));
  put(root / "pts", "short.pts", std::string("version: 1\nn_points: 3\n{\n1 1\n}\n"));

  DlibDataset d;
  d.name = "seed";
  DlibImage im;
  im.file = "a.jpg";
  im.width = 640;
  im.height = 480;
  DlibBox b;
  b.top = 10;
  b.left = 20;
  b.width = 100;
  b.height = 100;
  b.parts = points_as_parts(p68);
  im.boxes = {b, b};
  im.boxes[1].ignore = true;
  d.images = {im};
  put(root / "dlib_xml", "two_faces.xml", format_dlib_xml(d).value());
  put(root / "dlib_xml", "fractional.xml", format_dlib_xml(d, {.integer_coordinates = false}).value());
  put(root / "dlib_xml", "cut.xml", format_dlib_xml(d).value().substr(0, 300));

  put(root / "annotation", "two_faces.avateer.json", format_annotation(fixtures::annotation()).value());
  put(root / "template_manifest", "tiny.manifest.json", format_template_manifest(fixtures::manifest()).value());
  put(root / "dataset", "tiny.dataset.json", format_dataset(fixtures::dataset()).value());

  const auto container = encode_container(fixtures::container()).value();
  put(root / "model_container", "three_blocks.avtm", container);
  put(root / "model_container", "cut.avtm", std::vector<std::uint8_t>(container.begin(), container.begin() + 40));

  put(root / "skeleton_frame", "frame.bin", encode_skeleton_frame(fixtures::skeleton()).value());
  put(root / "face_frame", "500_landmarks.bin", encode_face_frame(fixtures::face_frame()).value());
  FaceFrame small = fixtures::face_frame(68, 80);
  small.visible.assign(68, true);
  small.visible[3] = false;
  small.weights.clear();
  small.head_pose.reset();
  put(root / "face_frame", "68_partly_visible.bin", encode_face_frame(small).value());
  FaceFrame faceless = small;  // a frame in which the capturer found no face
  faceless.landmarks.resize(0, 2);
  faceless.visible.clear();
  faceless.fit_quality.reset();
  put(root / "face_frame", "no_face.bin", encode_face_frame(faceless).value());
  put(root / "texture_frame", "tiny.bin", encode_texture_frame({"bob", 3, {0xFF, 0xD8, 0xFF, 0xE0, 0, 0, 0xFF, 0xD9}}).value());
  put(root / "channel_announce", "announce.bin", encode_channel_announce(fixtures::announce()).value());

  std::printf("wrote %d seed files under %s\n", written, root.c_str());
  return 0;
}
