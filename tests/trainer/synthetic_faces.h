// Synthetic faces for the trainer's tests: shapes generated from known modes and drawn with
// OpenCV (train_synthetic_test.cpp: the profile search; train_cascade_test.cpp: the cascade).
#pragma once

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "avateer/asm_core/model.h"
#include "avateer/numerics/similarity_2d.h"
#include "avateer/trainer/profile_training.h"

namespace avateer::trainer::synthetic {

constexpr int kOuter = 24, kEye = 4, kMouth = 8, kN = kOuter + 2 * kEye + kMouth;
constexpr int kEyeA = kOuter, kEyeB = kOuter + kEye, kMouthAt = kOuter + 2 * kEye;
constexpr double kPi = 3.14159265358979323846;

// A "face", symmetric about x = 0, y down: a head outline (24 points), two diamond eyes (top,
// right, bottom, left) and a wide elliptic mouth (8 points); three symmetric modes (head width,
// mouth height on the face, eye spacing).
inline Eigen::MatrixX2d generated_shape(const Eigen::Vector3d& b) {
  Eigen::MatrixX2d s(kN, 2);
  for (int i = 0; i < kOuter; ++i) {
    const double t = 2 * kPi * i / kOuter;
    s.row(i) << (0.8 + 0.08 * b[0]) * std::sin(t), -std::cos(t);
  }
  const double ex = 0.35 + 0.04 * b[2];
  for (int e = 0; e < 2; ++e) {
    const double cx = e == 0 ? -ex : ex, cy = -0.2;
    const int at = e == 0 ? kEyeA : kEyeB;
    s.row(at + 0) << cx, cy - 0.07;
    s.row(at + 1) << cx + 0.14, cy;
    s.row(at + 2) << cx, cy + 0.07;
    s.row(at + 3) << cx - 0.14, cy;
  }
  for (int i = 0; i < kMouth; ++i) {
    const double t = 2 * kPi * i / kMouth;
    s.row(kMouthAt + i) << 0.32 * std::sin(t), 0.45 + 0.06 * b[1] - 0.09 * std::cos(t);
  }
  return s;
}

inline asm_core::LandmarkInfo synthetic_landmarks() {
  asm_core::LandmarkInfo info;
  info.mirror.resize(kN);
  info.neighbours.resize(kN);
  auto loop = [&info](int first, int count) {
    for (int i = 0; i < count; ++i) {
      info.neighbours[static_cast<std::size_t>(first + i)] = {first + (i + count - 1) % count, first + (i + 1) % count};
    }
  };
  loop(0, kOuter);
  loop(kEyeA, kEye);
  loop(kEyeB, kEye);
  loop(kMouthAt, kMouth);
  for (int i = 0; i < kOuter; ++i) info.mirror[static_cast<std::size_t>(i)] = (kOuter - i) % kOuter;
  const int eye_mirror[4] = {0, 3, 2, 1};  // top, right, bottom, left -> top, left, bottom, right
  for (int k = 0; k < kEye; ++k) {
    info.mirror[static_cast<std::size_t>(kEyeA + k)] = kEyeB + eye_mirror[k];
    info.mirror[static_cast<std::size_t>(kEyeB + k)] = kEyeA + eye_mirror[k];
  }
  for (int i = 0; i < kMouth; ++i) info.mirror[static_cast<std::size_t>(kMouthAt + i)] = kMouthAt + (kMouth - i) % kMouth;
  info.model_normals = Eigen::MatrixX2d::Zero(kN, 2);
  info.weights = Eigen::VectorXd::Ones(kN);
  return info;
}

inline cv::Mat render(const Eigen::MatrixX2d& shape, std::uint64_t noise_seed) {
  cv::Mat image(240, 240, CV_8UC1);
  cv::RNG noise(noise_seed);  // never cv::theRNG(): tests must not depend on each other's order
  noise.fill(image, cv::RNG::NORMAL, 110, 25);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 4);
  auto poly = [&shape](int first, int count) {
    std::vector<cv::Point> p;
    for (int i = first; i < first + count; ++i) p.emplace_back(cvRound(shape(i, 0) * 16), cvRound(shape(i, 1) * 16));
    return std::vector<std::vector<cv::Point>>{p};
  };
  cv::fillPoly(image, poly(0, kOuter), cv::Scalar(180), cv::LINE_AA, 4);
  cv::polylines(image, poly(0, kOuter), true, cv::Scalar(230), 2, cv::LINE_AA, 4);
  cv::fillPoly(image, poly(kEyeA, kEye), cv::Scalar(40), cv::LINE_AA, 4);
  cv::fillPoly(image, poly(kEyeB, kEye), cv::Scalar(40), cv::LINE_AA, 4);
  cv::fillPoly(image, poly(kMouthAt, kMouth), cv::Scalar(70), cv::LINE_AA, 4);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  return image;
}

// A random face: modes ~ N(0, 1), then a similarity into a 240 x 240 image.
inline TrainingSample random_face(std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d b(g(rng), g(rng), g(rng));
  const double scale = 70 + 10 * u(rng), angle = 0.04 * u(rng);
  const numerics::Similarity2d t{scale * std::cos(angle), scale * std::sin(angle), {120 + 10 * u(rng), 120 + 10 * u(rng)}};
  TrainingSample s;
  s.shape = t.apply(generated_shape(b));
  s.image = render(s.shape, rng());
  return s;
}

}  // namespace avateer::trainer::synthetic
