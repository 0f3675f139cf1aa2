// Private: Pose and Camera to and from JSON (shared by the annotation format and later ones).
#pragma once

#include <nlohmann/json.hpp>

#include "avateer/data_schema/pose.h"
#include "json_in.h"

namespace avateer::schema::detail {

inline constexpr double kUnitQuaternionTolerance = 1e-6;

inline Status validate_pose(const Pose& p, const std::string& field) {
  const Eigen::Vector4d q = p.rotation.coeffs();
  if (!q.allFinite() || std::abs(q.norm() - 1.0) > kUnitQuaternionTolerance) {
    return Error(ErrorKind::kInvalid, "", field + ".rotation", "expected a unit quaternion (|q| = 1 within 1e-6)");
  }
  if (!p.translation.allFinite()) return Error(ErrorKind::kInvalid, "", field + ".translation", "not finite");
  if (!std::isfinite(p.scale) || p.scale <= 0) return Error(ErrorKind::kInvalid, "", field + ".scale", "expected a finite number > 0");
  return Ok{};
}

inline Status validate_camera(const Camera& c, const std::string& field) {
  if (!std::isfinite(c.focal_px) || c.focal_px <= 0) return Error(ErrorKind::kInvalid, "", field + ".focal_px", "expected a finite number > 0");
  if (!c.principal_px.allFinite()) return Error(ErrorKind::kInvalid, "", field + ".principal_px", "not finite");
  return Ok{};
}

inline Pose read_pose(const JsonIn& in) {
  in.object({"rotation", "translation", "scale"});
  Pose p;
  const JsonIn r = in["rotation"];
  r.array(4, 4);
  p.rotation = Eigen::Quaterniond(r.at(0).number(-1.1, 1.1), r.at(1).number(-1.1, 1.1), r.at(2).number(-1.1, 1.1), r.at(3).number(-1.1, 1.1));
  if (std::abs(p.rotation.norm() - 1.0) > kUnitQuaternionTolerance) r.fail("expected a unit quaternion [w, x, y, z] (|q| = 1 within 1e-6)");
  const JsonIn t = in["translation"];
  t.array(3, 3);
  p.translation = {t.at(0).number(), t.at(1).number(), t.at(2).number()};
  p.scale = in["scale"].number(0);
  if (p.scale <= 0) in["scale"].fail("expected a number > 0");
  return p;
}

inline nlohmann::ordered_json write_pose(const Pose& p) {
  const Eigen::Quaterniond& q = p.rotation;
  return {{"rotation", {q.w(), q.x(), q.y(), q.z()}}, {"translation", {p.translation.x(), p.translation.y(), p.translation.z()}}, {"scale", p.scale}};
}

inline Camera read_camera(const JsonIn& in) {
  in.object({"model", "focal_px", "principal_px"});
  Camera c;
  c.model = in["model"].choice({"pinhole", "weak_perspective"}) == 0 ? CameraModel::kPinhole : CameraModel::kWeakPerspective;
  c.focal_px = in["focal_px"].number(0);
  if (c.focal_px <= 0) in["focal_px"].fail("expected a number > 0");
  const JsonIn pp = in["principal_px"];
  pp.array(2, 2);
  c.principal_px = {pp.at(0).number(), pp.at(1).number()};
  return c;
}

inline nlohmann::ordered_json write_camera(const Camera& c) {
  return {{"model", c.model == CameraModel::kPinhole ? "pinhole" : "weak_perspective"},
          {"focal_px", c.focal_px},
          {"principal_px", {c.principal_px.x(), c.principal_px.y()}}};
}

}  // namespace avateer::schema::detail
