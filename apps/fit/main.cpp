// avateer-fit: a trained ASM model fitted to photos.
//   avateer-fit --model MODEL --out DIR [--overlay] [--all-faces] IMAGE...
// Every face the model's detector finds is fitted (Landmarker::find_faces, largest box first).
// Where one face per image is written, the rule is "largest box": the face whose detection box
// has the largest area. For every image where a face is found: DIR/<stem>.pts (iBUG convention,
// 1-based) for that face; --all-faces adds DIR/<stem>_face<k>.pts for each face k (0 = largest).
// For a dense model the .pts holds its 68 correspondence vertices, and DIR/<stem>.avateer.json
// holds every landmark (origin "auto"; the largest box's face, or every face with --all-faces).
// --overlay writes DIR/<stem>_overlay.png with every face (the written one in green).
// An image with no face gets no files and a line on stderr; the exit code stays 0. An image that
// cannot be read is an error on stderr, and the exit code is 1 (the other images are still fitted).
#include <CLI/CLI.hpp>

#include <cmath>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "avateer/asm_core/landmarker.h"
#include "avateer/asm_core/model_io.h"
#include "avateer/data_schema/annotation.h"
#include "avateer/data_schema/files.h"
#include "avateer/data_schema/ibug_pts.h"

namespace fs = std::filesystem;
using namespace avateer;

namespace {

schema::Annotation dense_annotation(const asm_core::AsmModel& m, const fs::path& image, const cv::Mat& pixels, const std::string& sha,
                                    const std::vector<asm_core::LandmarkedFace>& faces, bool all) {
  schema::Annotation a;
  a.image = {fs::absolute(image).lexically_normal().string(), pixels.cols, pixels.rows, sha};  // the annotation lives elsewhere
  a.template_ref = {m.template_link ? m.template_link->id : std::string("ibug68"), m.landmark_count()};
  for (std::size_t k = 0; k < faces.size() && (all || k == 0); ++k) {
    schema::AnnotatedFace f;
    f.landmarks = faces[k].fit.shape;
    f.visible.assign(static_cast<std::size_t>(m.landmark_count()), true);
    f.camera.focal_px = std::max(pixels.cols, pixels.rows);
    f.camera.principal_px = {(pixels.cols - 1) / 2.0, (pixels.rows - 1) / 2.0};
    f.origin = schema::AnnotationOrigin::kAutoFit;
    a.faces.push_back(std::move(f));
  }
  return a;
}

Status write_overlay(const fs::path& path, cv::Mat image, const std::vector<asm_core::LandmarkedFace>& faces) {
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const auto& f = faces[k];
    const cv::Scalar colour = k == 0 ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 200, 255);
    cv::rectangle(image, cv::Rect2d(f.box.x, f.box.y, f.box.width, f.box.height), cv::Scalar(255, 128, 0), 1);
    const double r = std::max(1.0, f.box.width / 150.0);
    for (Eigen::Index i = 0; i < f.fit.shape.rows(); ++i) {
      cv::circle(image, cv::Point2d(f.fit.shape(i, 0), f.fit.shape(i, 1)), static_cast<int>(std::lround(r)), colour, -1, cv::LINE_AA);
    }
  }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) return Error(ErrorKind::kIo, path.string(), "png", "cannot encode");
  return schema::write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "avateer-fit: fit a trained Active Shape Model to photos. Every face the model's detector finds is fitted; "
      "<stem>.pts holds one face per image, chosen by the rule \"largest box\" (the largest detection box); "
      "--all-faces writes every face"};
  std::string model_path, out;
  bool overlay = false, all_faces = false;
  std::vector<std::string> images;
  app.add_option("--model", model_path, "The model file (avateer-train --out)")->required();
  app.add_option("--out", out, "The folder to write into (made if needed): <stem>.pts of the face with the largest box")->required();
  app.add_flag("--overlay", overlay, "Also write <stem>_overlay.png with the landmarks drawn");
  app.add_flag("--all-faces", all_faces, "Also write <stem>_face<k>.pts for every face found (k = 0: the largest box)");
  app.add_option("images", images, "Images to fit")->required();
  CLI11_PARSE(app, argc, argv);

  auto model = asm_core::read_model(model_path);
  if (!model) {
    std::cerr << "avateer-fit: " << model.error().message() << "\n";
    return 1;
  }
  const bool dense = model->template_link.has_value();
  auto lm = asm_core::Landmarker::create(std::move(model).value());
  if (!lm) {
    std::cerr << "avateer-fit: " << lm.error().message() << "\n";
    return 1;
  }
  if (!lm->detector_note().empty()) std::cerr << "avateer-fit: note: " << lm->detector_note() << "\n";
  std::cout << "detector: " << lm->detector_name() << "; one face per image: the largest box\n";
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "avateer-fit: " << out << ": cannot make the folder: " << ec.message() << "\n";
    return 1;
  }
  int status = 0, found = 0;
  for (const std::string& path : images) {
    const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
    if (image.empty()) {
      std::cerr << "avateer-fit: " << path << ": cannot be read or decoded as an image\n";
      status = 1;
      continue;
    }
    auto faces = lm->find_faces(image);
    if (!faces) {
      std::cerr << "avateer-fit: " << path << ": " << faces.error().message() << "\n";
      status = 1;
      continue;
    }
    if (faces->empty()) {
      std::cerr << "avateer-fit: " << path << ": no face found\n";
      continue;
    }
    ++found;
    const std::string stem = fs::path(path).stem().string();
    const fs::path dir(out);
    auto write = [&](const fs::path& p, const Eigen::MatrixX2d& pts) {
      if (Status s = schema::write_pts(p, pts); !s) {
        std::cerr << "avateer-fit: " << s.error().message() << "\n";
        status = 1;
      }
    };
    if ((*faces)[0].points68.rows() == 68) write(dir / (stem + ".pts"), (*faces)[0].points68);
    if (all_faces) {
      for (std::size_t k = 0; k < faces->size(); ++k) {
        if ((*faces)[k].points68.rows() == 68) write(dir / (stem + "_face" + std::to_string(k) + ".pts"), (*faces)[k].points68);
      }
    }
    if (dense) {
      auto sha = schema::sha256_file(path);
      if (!sha) {
        std::cerr << "avateer-fit: " << sha.error().message() << "\n";
        status = 1;
      } else {
        const schema::Annotation a = dense_annotation(lm->model(), path, image, *sha, *faces, all_faces);
        if (Status s = schema::write_annotation(dir / (stem + ".avateer.json"), a); !s) {
          std::cerr << "avateer-fit: " << s.error().message() << "\n";
          status = 1;
        }
      }
    }
    if (overlay) {
      if (Status s = write_overlay(dir / (stem + "_overlay.png"), image.clone(), *faces); !s) {
        std::cerr << "avateer-fit: " << s.error().message() << "\n";
        status = 1;
      }
    }
    const asm_core::FaceBox& b = (*faces)[0].box;
    std::cout << path << ": " << faces->size() << " face(s); wrote the largest box (" << std::lround(b.width) << "x" << std::lround(b.height)
              << " px at " << std::lround(b.x) << "," << std::lround(b.y) << "), quality " << (*faces)[0].fit.quality
              << (all_faces && faces->size() > 1 ? "; --all-faces: every face" : "") << "\n";
  }
  std::cout << "fitted " << found << " of " << images.size() << " images into " << out << "\n";
  return status;
}
