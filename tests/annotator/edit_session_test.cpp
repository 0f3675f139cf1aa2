// Tests of annotator/edit_session.h: vertex drags, marks, sliders, and the session (undo, save,
// autosave, edit time, crash recovery), on the default template with a fake clock.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>

#include "avateer/annotator/edit_session.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/projection.h"
#include "avateer/data_schema/files.h"
#include "testing.h"

namespace avateer::annotator {
namespace {

namespace fs = std::filesystem;
using schema::CameraModel;

const face::FaceTemplate& tmpl() {
  static const face::FaceTemplate t = face::generate_default_template();
  return t;
}

int ibug(int k) { return tmpl().manifest.ibug68[k]; }

// A face turned a little (yaw 20, pitch -10, roll 5 degrees) in a 640 x 480 image.
FaceEdit posed_edit(CameraModel model) {
  FaceEdit e;
  e.state.pose.rotation = Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.17, Eigen::Vector3d::UnitX()) *
                          Eigen::AngleAxisd(0.09, Eigen::Vector3d::UnitZ());
  e.state.camera.model = model;
  e.state.camera.principal_px = {320, 240};
  if (model == CameraModel::kPinhole) {
    e.state.pose.translation = {0.01, -0.02, -0.6};
    e.state.pose.scale = 1.1;
    e.state.camera.focal_px = 800;
  } else {
    e.state.pose.translation = {0.02, 0.01, 0};
    e.state.pose.scale = 1.3;
    e.state.camera.focal_px = 1500;
  }
  e.state.weights = {{"AU12_L", 0.4}, {"face_width", -0.3}};
  return e;
}

Eigen::Vector2d landmark(const FaceEdit& e, int v) {
  auto f = to_annotated_face(tmpl(), e);
  EXPECT_TRUE(f) << f.error().message();
  return f->landmarks.row(v).transpose();
}

const schema::VertexOffset* find_offset(const FaceEdit& e, int v) {
  auto it = std::find_if(e.state.offsets.begin(), e.state.offsets.end(), [&](const schema::VertexOffset& o) { return o.vertex == v; });
  return it == e.state.offsets.end() ? nullptr : &*it;
}

int first_hidden(const schema::AnnotatedFace& f) {
  auto it = std::find(f.visible.begin(), f.visible.end(), false);
  return it == f.visible.end() ? -1 : static_cast<int>(it - f.visible.begin());
}

void expect_sorted_unique(const FaceEdit& e) {
  for (std::size_t k = 1; k < e.state.offsets.size(); ++k) EXPECT_LT(e.state.offsets[k - 1].vertex, e.state.offsets[k].vertex);
}

schema::Annotation make_annotation(const std::vector<FaceEdit>& faces) {
  schema::Annotation a;
  a.image = {"photo.jpg", 640, 480, schema::sha256_hex(std::string_view("photo bytes"))};
  a.template_ref = {tmpl().manifest.id, tmpl().vertex_count()};
  for (const FaceEdit& e : faces) a.faces.push_back(to_annotated_face(tmpl(), e).value());
  return a;
}

FaceEdit with_weight(FaceEdit e, double w) {
  e.state.weights["AU26"] = w;
  return e;
}

double au26(const EditSession& s, int k = 0) {
  auto it = s.face(k).state.weights.find("AU26");
  return it == s.face(k).state.weights.end() ? 0.0 : it->second;
}

// --- drags ---------------------------------------------------------------------------------------

class DragTest : public ::testing::TestWithParam<CameraModel> {};

TEST_P(DragTest, DraggedVerticesFollowTheMouse) {
  const FaceEdit e = posed_edit(GetParam());
  const Eigen::Vector2d delta(3.5, -2.25);
  for (int v : {ibug(30), ibug(48), ibug(36), ibug(8)}) {
    const Eigen::Vector2d before = landmark(e, v);
    auto moved = drag_vertices(tmpl(), e, {v}, delta, {.radius = 0.015});
    ASSERT_TRUE(moved) << moved.error().message();
    EXPECT_LT((landmark(*moved, v) - (before + delta)).norm(), 1e-6) << "vertex " << v;
    expect_sorted_unique(*moved);
  }
  // Several vertices at once, onto existing offsets: each follows the mouse.
  FaceEdit start = drag_vertices(tmpl(), e, {ibug(51)}, {1, 1}, {.radius = 0.02}).value();
  const std::vector<int> both = {ibug(48), ibug(54), ibug(51)};
  auto moved = drag_vertices(tmpl(), start, both, delta, {.radius = 0.02});
  ASSERT_TRUE(moved) << moved.error().message();
  for (int v : both) EXPECT_LT((landmark(*moved, v) - (landmark(start, v) + delta)).norm(), 1e-6) << "vertex " << v;
  expect_sorted_unique(*moved);
}

TEST_P(DragTest, FalloffWeightsFollowTheFormula) {
  const FaceEdit e = posed_edit(GetParam());
  const int v = ibug(48);
  const double radius = 0.02;
  FaceEdit moved = drag_vertices(tmpl(), e, {v}, {4, 3}, {.radius = radius}).value();
  const Eigen::MatrixX3d shape = face::evaluate_shape(tmpl(), e.state.weights).value();
  const schema::VertexOffset* own = find_offset(moved, v);
  ASSERT_NE(own, nullptr);
  int neighbours = 0;
  for (int i = 0; i < tmpl().vertex_count(); ++i) {
    const double d = (shape.row(i) - shape.row(v)).norm();
    const schema::VertexOffset* o = find_offset(moved, i);
    if (d >= radius) {
      EXPECT_EQ(o, nullptr) << "vertex " << i << " at " << d;
      continue;
    }
    const double w = std::pow(1 - (d / radius) * (d / radius), 2);
    ASSERT_NE(o, nullptr) << "vertex " << i << " at " << d;
    EXPECT_LT((o->delta - w * own->delta).norm(), 1e-15) << "vertex " << i;
    if (i != v) ++neighbours;
  }
  EXPECT_GT(neighbours, 3);
}

TEST_P(DragTest, RadiusZeroMovesOnlyTheVertex) {
  const FaceEdit e = posed_edit(GetParam());
  const int v = ibug(33);
  auto moved = drag_vertices(tmpl(), e, {v}, {-2, 5});
  ASSERT_TRUE(moved);
  ASSERT_EQ(moved->state.offsets.size(), 1u);
  EXPECT_EQ(moved->state.offsets[0].vertex, v);
  const auto a = to_annotated_face(tmpl(), e).value(), b = to_annotated_face(tmpl(), *moved).value();
  for (int i = 0; i < tmpl().vertex_count(); ++i) {
    if (i != v) {
      EXPECT_EQ(a.landmarks.row(i), b.landmarks.row(i)) << "vertex " << i;
    }
  }
  EXPECT_LT((b.landmarks.row(v) - a.landmarks.row(v) - Eigen::RowVector2d(-2, 5)).norm(), 1e-6);
}

TEST_P(DragTest, OffsetsSurviveAChangeOfPose) {
  FaceEdit e = posed_edit(GetParam());
  const int v = ibug(57);
  e = drag_vertices(tmpl(), e, {v}, {2, 6}, {.radius = 0.01}).value();
  const std::vector<schema::VertexOffset> offsets = e.state.offsets;
  e.state.pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()));
  e.state.pose.translation += Eigen::Vector3d(0.03, 0.0, -0.05);
  e.state.weights["AU26"] = 0.5;
  const schema::AnnotatedFace f = to_annotated_face(tmpl(), e).value();
  EXPECT_EQ(f.offsets, offsets);
  Eigen::MatrixX3d shape = face::evaluate_shape(tmpl(), e.state.weights).value();
  for (const schema::VertexOffset& o : offsets) shape.row(o.vertex) += o.delta.transpose();
  const face::Projection p = face::project(shape, e.state.pose, e.state.camera);
  EXPECT_LT((f.landmarks - p.pixels).cwiseAbs().maxCoeff(), 1e-9);
  // A second drag of the same vertex adds to its offset.
  const Eigen::Vector3d first = find_offset(e, v)->delta;
  FaceEdit again = drag_vertices(tmpl(), e, {v}, {1, 0}).value();
  EXPECT_EQ(again.state.offsets.size(), e.state.offsets.size());
  EXPECT_GT((find_offset(again, v)->delta - first).norm(), 0);
  EXPECT_LT((landmark(again, v) - landmark(e, v) - Eigen::Vector2d(1, 0)).norm(), 1e-6);
  expect_sorted_unique(again);
}

INSTANTIATE_TEST_SUITE_P(Cameras, DragTest, ::testing::Values(CameraModel::kPinhole, CameraModel::kWeakPerspective),
                         [](const ::testing::TestParamInfo<CameraModel>& i) {
                           return std::string(i.param == CameraModel::kPinhole ? "Pinhole" : "WeakPerspective");
                         });

TEST(Drag, SymmetricDragMirrorsOntoThePartners) {
  const FaceEdit e = posed_edit(CameraModel::kPinhole);
  const auto& sym = tmpl().manifest.symmetry;
  const int v = ibug(48), p = *sym[v];
  ASSERT_NE(v, p);
  FaceEdit one = drag_vertices(tmpl(), e, {v}, {3, -4}, {.symmetric = true}).value();
  ASSERT_EQ(one.state.offsets.size(), 2u);
  const Eigen::Vector3d d = find_offset(one, v)->delta;
  EXPECT_EQ(find_offset(one, p)->delta, Eigen::Vector3d(-d.x(), d.y(), d.z()));
  EXPECT_LT((landmark(one, v) - landmark(e, v) - Eigen::Vector2d(3, -4)).norm(), 1e-6);

  // With a falloff, on the symmetric neutral: every offset has its mirror at the partner.
  FaceEdit sym_e = e;
  sym_e.state.weights.clear();
  FaceEdit wide = drag_vertices(tmpl(), sym_e, {v}, {3, -4}, {.radius = 0.015, .symmetric = true}).value();
  int mirrored = 0;
  for (const schema::VertexOffset& o : wide.state.offsets) {
    const int q = *sym[o.vertex];
    if (q == o.vertex) continue;
    const schema::VertexOffset* m = find_offset(wide, q);
    ASSERT_NE(m, nullptr) << "vertex " << o.vertex;
    EXPECT_LT((m->delta - Eigen::Vector3d(-o.delta.x(), o.delta.y(), o.delta.z())).norm(), 1e-15);
    ++mirrored;
  }
  EXPECT_GT(mirrored, 6);
  expect_sorted_unique(wide);
}

TEST(Drag, MidlineVerticesKeepDxZeroWhenSymmetric) {
  const FaceEdit e = posed_edit(CameraModel::kWeakPerspective);
  const auto& sym = tmpl().manifest.symmetry;
  const int v = ibug(51);  // upper lip, on the midline
  ASSERT_EQ(*sym[v], v);
  FaceEdit plain = drag_vertices(tmpl(), e, {v}, {5, 1}, {.radius = 0.02}).value();
  EXPECT_NE(find_offset(plain, v)->delta.x(), 0);
  FaceEdit symmetric = drag_vertices(tmpl(), e, {v}, {5, 1}, {.radius = 0.02, .symmetric = true}).value();
  int midline = 0;
  for (const schema::VertexOffset& o : symmetric.state.offsets) {
    if (*sym[o.vertex] != o.vertex) continue;
    EXPECT_EQ(o.delta.x(), 0) << "vertex " << o.vertex;
    ++midline;
  }
  EXPECT_GT(midline, 1);
  EXPECT_EQ(find_offset(symmetric, v)->delta.y(), find_offset(plain, v)->delta.y());
}

TEST(Drag, RefusesBadInput) {
  const FaceEdit e = posed_edit(CameraModel::kPinhole);
  auto none = drag_vertices(tmpl(), e, {}, {1, 1});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().field(), "vertices");
  auto out = drag_vertices(tmpl(), e, {3, tmpl().vertex_count()}, {1, 1});
  ASSERT_FALSE(out);
  EXPECT_EQ(out.error().field(), "vertices[1]");
  EXPECT_FALSE(drag_vertices(tmpl(), e, {3}, {1, 1}, {.radius = -1}));
}

TEST(Drag, ClearOffsetsAndPick) {
  FaceEdit e = posed_edit(CameraModel::kPinhole);
  e = drag_vertices(tmpl(), e, {ibug(48), ibug(54)}, {3, 3}).value();
  EXPECT_EQ(clear_offsets(e, {ibug(48)}).state.offsets.size(), 1u);
  EXPECT_TRUE(clear_offsets(e).state.offsets.empty());

  const schema::AnnotatedFace f = to_annotated_face(tmpl(), e).value();
  const int v = ibug(30);
  ASSERT_TRUE(f.visible[v]);
  const Eigen::Vector2d at = f.landmarks.row(v).transpose() + Eigen::Vector2d(0.3, -0.2);
  EXPECT_EQ(pick_vertex(f, at, 2.0), v);
  EXPECT_EQ(pick_vertex(f, Eigen::Vector2d(-500, -500), 10.0), std::nullopt);
  const int hidden = first_hidden(f);
  ASSERT_GE(hidden, 0);
  const Eigen::Vector2d h = f.landmarks.row(hidden).transpose();
  EXPECT_NE(pick_vertex(f, h, 1e-9), hidden);
  EXPECT_EQ(pick_vertex(f, h, 1e-9, /*include_hidden=*/true), hidden);
}

// --- marks and the saved face --------------------------------------------------------------------

TEST(FaceEdit, MarksRoundTripThroughTheSavedFile) {
  FaceEdit e = posed_edit(CameraModel::kPinhole);
  e = drag_vertices(tmpl(), e, {ibug(8)}, {0, 4}, {.radius = 0.01}).value();
  const schema::AnnotatedFace computed = to_annotated_face(tmpl(), e).value();
  const int hidden = first_hidden(computed);
  ASSERT_GE(hidden, 0);
  ASSERT_TRUE(computed.visible[ibug(30)]);
  e = mark_visibility(e, {hidden}, true);
  e = mark_visibility(e, {ibug(30), ibug(33)}, false);
  e = mark_visibility(e, {ibug(33)}, std::nullopt);
  const std::map<int, bool> marks = {{hidden, true}, {ibug(30), false}};
  EXPECT_EQ(e.visibility_marks, marks);

  const schema::AnnotatedFace f = to_annotated_face(tmpl(), e).value();
  EXPECT_TRUE(f.visible[hidden]);
  EXPECT_FALSE(f.visible[ibug(30)]);
  auto back = edit_from_face(tmpl(), f);
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(*back, e);
  EXPECT_EQ(to_annotated_face(tmpl(), *back).value(), f);

  testing::ScratchDir dir;
  ASSERT_TRUE(schema::write_annotation(dir / "photo.avateer.json", make_annotation({e})));
  auto read = schema::read_annotation(dir / "photo.avateer.json");
  ASSERT_TRUE(read) << read.error().message();
  auto reread = edit_from_face(tmpl(), read->faces[0]);
  ASSERT_TRUE(reread);
  EXPECT_EQ(reread->visibility_marks, marks);
  EXPECT_EQ(to_annotated_face(tmpl(), *reread).value(), f);
}

TEST(FaceEdit, AcceptsForeignLandmarksAndRefusesMisfits) {
  schema::AnnotatedFace f = to_annotated_face(tmpl(), posed_edit(CameraModel::kPinhole)).value();
  schema::AnnotatedFace foreign = f;
  foreign.landmarks.setConstant(7);
  auto e = edit_from_face(tmpl(), foreign);
  ASSERT_TRUE(e);
  EXPECT_EQ(to_annotated_face(tmpl(), *e).value(), f);  // landmarks recomputed

  schema::AnnotatedFace bad = f;
  bad.landmarks.conservativeResize(10, 2);
  EXPECT_EQ(edit_from_face(tmpl(), bad).error().field(), "landmarks");
  bad = f;
  bad.weights["no_such_shape"] = 0.5;
  EXPECT_EQ(edit_from_face(tmpl(), bad).error().field(), "weights.no_such_shape");
  bad = f;
  bad.offsets = {{tmpl().vertex_count() + 2, Eigen::Vector3d(0, 0, 0.001)}};
  EXPECT_EQ(edit_from_face(tmpl(), bad).error().field(), "offsets[0]");
}

// --- sliders -------------------------------------------------------------------------------------

TEST(ShapeControls, GroupsPartnersAndRanges) {
  const std::vector<ShapeGroupControls> groups = shape_controls(tmpl());
  ASSERT_EQ(groups.size(), 4u);
  EXPECT_EQ(groups[0].group, schema::BlendshapeGroup::kAnthropometric);
  EXPECT_EQ(groups[0].label, "Anthropometric");
  EXPECT_EQ(groups[1].label, "Expression (FACS AU)");
  EXPECT_EQ(groups[2].label, "MPEG-4 FAP");
  EXPECT_EQ(groups[3].label, "Caricature");
  std::size_t total = 0;
  std::map<std::string, ShapeControl> by_name;
  for (const ShapeGroupControls& g : groups) {
    std::ptrdiff_t last = -1;
    for (const ShapeControl& c : g.controls) {
      const schema::BlendshapeInfo* info = tmpl().manifest.find_blendshape(c.name);
      ASSERT_NE(info, nullptr);
      EXPECT_EQ(info->group, g.group);
      const std::ptrdiff_t at = info - tmpl().manifest.blendshapes.data();
      EXPECT_GT(at, last) << c.name << " out of manifest order";
      last = at;
      by_name[c.name] = c;
    }
    total += g.controls.size();
  }
  EXPECT_EQ(total, tmpl().manifest.blendshapes.size());
  EXPECT_EQ(by_name.at("AU12_L").partner, "AU12_R");
  EXPECT_EQ(by_name.at("AU12_R").partner, "AU12_L");
  EXPECT_EQ(by_name.at("raise_cornerlip_L").partner, "raise_cornerlip_R");
  EXPECT_EQ(by_name.at("AU26").partner, std::nullopt);
  EXPECT_EQ(by_name.at("AU12_L").lower, 0);
  EXPECT_EQ(by_name.at("AU12_L").upper, 1);
  EXPECT_EQ(by_name.at("face_width").lower, -1);
  EXPECT_EQ(by_name.at("open_jaw").lower, -1);
}

TEST(ShapeControls, SetWeightLinkedUnlinkedAndClamped) {
  const FaceEdit e;
  FaceEdit linked = set_weight(tmpl(), e, "AU12_L", 0.6, true);
  EXPECT_EQ(linked.state.weights, (face::Weights{{"AU12_L", 0.6}, {"AU12_R", 0.6}}));
  FaceEdit single = set_weight(tmpl(), linked, "AU12_R", 0.2, false);
  EXPECT_EQ(single.state.weights, (face::Weights{{"AU12_L", 0.6}, {"AU12_R", 0.2}}));
  EXPECT_EQ(set_weight(tmpl(), e, "AU26", 1.7, true).state.weights, (face::Weights{{"AU26", 1.0}}));
  EXPECT_EQ(set_weight(tmpl(), e, "AU26", -0.5, false).state.weights, face::Weights{});
  EXPECT_EQ(set_weight(tmpl(), e, "face_width", -3, false).state.weights, (face::Weights{{"face_width", -1.0}}));
  EXPECT_EQ(set_weight(tmpl(), linked, "AU12_L", 0, true).state.weights, face::Weights{});
  EXPECT_EQ(set_weight(tmpl(), linked, "no_such_shape", 0.5, true), linked);
}

TEST(ShapeControls, ResetGroup) {
  FaceEdit e = set_weight(tmpl(), FaceEdit{}, "AU12_L", 0.6, true);
  e = set_weight(tmpl(), e, "face_width", 0.4, false);
  e = set_weight(tmpl(), e, "open_jaw", 0.3, false);
  EXPECT_EQ(reset_group(tmpl(), e, schema::BlendshapeGroup::kExpression).state.weights, (face::Weights{{"face_width", 0.4}, {"open_jaw", 0.3}}));
  EXPECT_EQ(reset_group(tmpl(), e, schema::BlendshapeGroup::kAnthropometric).state.weights.count("face_width"), 0u);
}

// --- the session ---------------------------------------------------------------------------------

TEST(EditSession, UndoRedoSequence) {
  testing::ScratchDir dir;
  const FaceEdit base = posed_edit(CameraModel::kPinhole);
  auto s = EditSession::open(tmpl(), dir / "photo.jpg", {}, make_annotation({base}));
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_TRUE(s->has_faces());
  EXPECT_TRUE(s->dirty());
  EXPECT_FALSE(s->can_undo());
  EXPECT_FALSE(s->undo());
  for (double w : {0.1, 0.2, 0.3}) {
    s->begin_edit();
    ASSERT_TRUE(s->set_face(0, with_weight(base, w / 2)));
    ASSERT_TRUE(s->set_face(0, with_weight(base, w)));  // the same step
  }
  EXPECT_TRUE(s->undo());
  EXPECT_EQ(au26(*s), 0.2);
  EXPECT_TRUE(s->undo());
  EXPECT_EQ(au26(*s), 0.1);
  EXPECT_TRUE(s->can_redo());
  EXPECT_TRUE(s->redo());
  EXPECT_EQ(au26(*s), 0.2);
  EXPECT_EQ(s->posed(0), to_annotated_face(tmpl(), s->face(0)).value());
  s->begin_edit();  // a new edit clears redo
  ASSERT_TRUE(s->set_face(0, with_weight(base, 0.5)));
  EXPECT_FALSE(s->can_redo());
  EXPECT_FALSE(s->redo());
  s->begin_edit();  // a step that changes nothing is not an undo step
  EXPECT_TRUE(s->undo());
  EXPECT_EQ(au26(*s), 0.2);
  EXPECT_TRUE(s->undo());
  EXPECT_EQ(au26(*s), 0.1);
  EXPECT_TRUE(s->undo());
  EXPECT_EQ(au26(*s), 0.0);
  EXPECT_FALSE(s->can_undo());
  EXPECT_FALSE(s->undo());

  // set_annotation is a step of its own.
  ASSERT_TRUE(s->set_annotation(make_annotation({with_weight(base, 0.9), base})));
  EXPECT_EQ(s->face_count(), 2);
  EXPECT_TRUE(s->undo());
  EXPECT_EQ(s->face_count(), 1);
  EXPECT_TRUE(s->redo());
  EXPECT_EQ(s->face_count(), 2);
  EXPECT_EQ(au26(*s), 0.9);
  EXPECT_EQ(s->face(0).origin, schema::AnnotationOrigin::kHuman);
  EXPECT_FALSE(s->set_face(2, base));
  FaceEdit broken = base;
  broken.state.pose.scale = 0;
  auto refused = s->set_face(1, broken);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().field(), "faces[1].pose.scale");
}

TEST(EditSession, UndoIsCappedAtMaxUndo) {
  testing::ScratchDir dir;
  const FaceEdit base = posed_edit(CameraModel::kWeakPerspective);
  auto s = EditSession::open(tmpl(), dir / "photo.jpg", {.max_undo = 3}, make_annotation({base}));
  ASSERT_TRUE(s);
  for (int k = 1; k <= 6; ++k) {
    s->begin_edit();
    ASSERT_TRUE(s->set_face(0, with_weight(base, 0.1 * k)));
  }
  int undone = 0;
  while (s->undo()) ++undone;
  EXPECT_EQ(undone, 3);
  EXPECT_NEAR(au26(*s), 0.3, 1e-12);
}

TEST(EditSession, SaveWritesAValidAnnotation) {
  testing::ScratchDir dir;
  const FaceEdit base = posed_edit(CameraModel::kPinhole);
  {
    auto empty = EditSession::open(tmpl(), dir / "photo.jpg");
    ASSERT_TRUE(empty);
    EXPECT_FALSE(empty->has_faces());
    EXPECT_FALSE(empty->dirty());
    EXPECT_FALSE(empty->save());
  }
  auto s = EditSession::open(tmpl(), dir / "photo.jpg", {}, make_annotation({base}));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->annotation_path(), dir / "photo.avateer.json");
  EXPECT_EQ(s->recovery_path(), dir / "photo.avateer.json.recovery");
  EXPECT_EQ(s->header().image.path, "photo.jpg");
  EXPECT_TRUE(s->header().faces.empty());
  s->begin_edit();
  ASSERT_TRUE(s->set_face(0, drag_vertices(tmpl(), s->face(0), {ibug(48)}, {2, 2}, {.radius = 0.01}).value()));
  ASSERT_TRUE(s->save());
  EXPECT_FALSE(s->dirty());
  auto read = schema::read_annotation(s->annotation_path());
  ASSERT_TRUE(read) << read.error().message();
  ASSERT_EQ(read->faces.size(), 1u);
  EXPECT_EQ(read->faces[0], s->posed(0));
  EXPECT_EQ(read->faces[0].origin, schema::AnnotationOrigin::kHuman);
  // Undo makes it dirty; redo back to the saved state makes it clean again.
  EXPECT_TRUE(s->undo());
  EXPECT_TRUE(s->dirty());
  EXPECT_TRUE(s->redo());
  EXPECT_FALSE(s->dirty());

  auto reopened = EditSession::open(tmpl(), dir / "photo.jpg");
  ASSERT_TRUE(reopened) << reopened.error().message();
  EXPECT_FALSE(reopened->dirty());
  EXPECT_FALSE(reopened->recovered());
  EXPECT_EQ(reopened->face(0), s->face(0));
}

TEST(EditSession, TickAutosavesAfterAutosaveSeconds) {
  testing::ScratchDir dir;
  const FaceEdit base = posed_edit(CameraModel::kPinhole);
  ASSERT_TRUE(schema::write_annotation(dir / "photo.avateer.json", make_annotation({base})));
  auto s = EditSession::open(tmpl(), dir / "photo.jpg");
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->dirty());
  ASSERT_TRUE(s->tick(0, false));
  s->begin_edit();
  ASSERT_TRUE(s->set_face(0, with_weight(base, 0.4)));
  EXPECT_TRUE(s->dirty());
  for (double now : {1.0, 10.0, 29.9}) {
    ASSERT_TRUE(s->tick(now, true));
    EXPECT_TRUE(s->dirty()) << now;
    EXPECT_EQ(schema::read_annotation(s->annotation_path())->faces[0].weights.count("AU26"), 0u) << now;
  }
  ASSERT_TRUE(s->tick(30.1, true));
  EXPECT_FALSE(s->dirty());
  EXPECT_EQ(schema::read_annotation(s->annotation_path())->faces[0].weights.at("AU26"), 0.4);
  EXPECT_FALSE(fs::exists(s->recovery_path()));
  // The next autosave counts from this one.
  ASSERT_TRUE(s->set_face(0, with_weight(base, 0.5)));
  ASSERT_TRUE(s->tick(59, true));
  EXPECT_TRUE(s->dirty());
  ASSERT_TRUE(s->tick(60.2, true));
  EXPECT_FALSE(s->dirty());
}

TEST(EditSession, EditSecondsAccumulateOnlyWhileActive) {
  testing::ScratchDir dir;
  const FaceEdit base = posed_edit(CameraModel::kPinhole);
  auto s = EditSession::open(tmpl(), dir / "photo.jpg", {.idle_seconds = 10}, make_annotation({base, base}));
  ASSERT_TRUE(s);
  ASSERT_TRUE(s->tick(100, true));
  ASSERT_TRUE(s->tick(101, true));
  EXPECT_EQ(s->face(0).edit_seconds, 1);                // no face edited yet: face 0
  ASSERT_TRUE(s->set_face(1, with_weight(base, 0.2)));  // the edit's own edit_seconds (0) is ignored
  ASSERT_TRUE(s->tick(102, true));
  ASSERT_TRUE(s->tick(105, false));  // idle for 3 s: counted
  ASSERT_TRUE(s->tick(130, false));  // counted up to 10 s after the last activity (112)
  ASSERT_TRUE(s->tick(140, false));  // not counted
  ASSERT_TRUE(s->tick(141, true));   // active again
  EXPECT_EQ(s->face(0).edit_seconds, 1);
  EXPECT_EQ(s->face(1).edit_seconds, 1 + 3 + 7 + 1);
  EXPECT_EQ(s->posed(1).edit_seconds, s->face(1).edit_seconds);
  // Undo keeps the edit time.
  ASSERT_TRUE(s->save());
  s->begin_edit();
  ASSERT_TRUE(s->set_face(1, with_weight(base, 0.3)));
  ASSERT_TRUE(s->tick(142, true));
  EXPECT_TRUE(s->undo());
  EXPECT_EQ(s->face(1).edit_seconds, 13);
  EXPECT_EQ(schema::read_annotation(s->annotation_path())->faces[1].edit_seconds, 12);
}

TEST(EditSession, RecoveryFileIsWrittenWhileDirtyAndPreferredOnReopen) {
  testing::ScratchDir dir;
  const FaceEdit base = posed_edit(CameraModel::kPinhole);
  ASSERT_TRUE(schema::write_annotation(dir / "photo.avateer.json", make_annotation({base})));
  fs::path recovery;
  {
    auto s = EditSession::open(tmpl(), dir / "photo.jpg", {.recovery_seconds = 2});
    ASSERT_TRUE(s);
    recovery = s->recovery_path();
    ASSERT_TRUE(s->tick(0, true));
    EXPECT_FALSE(fs::exists(recovery));  // nothing to recover
    s->begin_edit();
    ASSERT_TRUE(s->set_face(0, with_weight(base, 0.6)));
    ASSERT_TRUE(s->tick(0.5, true));
    ASSERT_TRUE(fs::exists(recovery));
    EXPECT_EQ(schema::read_annotation(recovery)->faces[0].weights.at("AU26"), 0.6);
    ASSERT_TRUE(s->set_face(0, with_weight(base, 0.7)));
    ASSERT_TRUE(s->tick(1.5, true));  // too soon
    EXPECT_EQ(schema::read_annotation(recovery)->faces[0].weights.at("AU26"), 0.6);
    ASSERT_TRUE(s->tick(2.6, true));
    EXPECT_EQ(schema::read_annotation(recovery)->faces[0].weights.at("AU26"), 0.7);
    EXPECT_EQ(schema::read_annotation(s->annotation_path())->faces[0].weights.count("AU26"), 0u);
  }  // a crash: the session dies without save()
  auto r = EditSession::open(tmpl(), dir / "photo.jpg");
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_TRUE(r->recovered());
  EXPECT_TRUE(r->recovery_note().empty());
  EXPECT_TRUE(r->dirty());
  EXPECT_EQ(au26(*r), 0.7);
  ASSERT_TRUE(r->save());
  EXPECT_FALSE(fs::exists(recovery));
  auto again = EditSession::open(tmpl(), dir / "photo.jpg");
  ASSERT_TRUE(again);
  EXPECT_FALSE(again->recovered());
  EXPECT_EQ(au26(*again), 0.7);

  // Before any save: the recovery file alone brings an auto-fit back.
  testing::ScratchDir fresh;
  {
    auto s = EditSession::open(tmpl(), fresh / "photo.jpg", {}, make_annotation({with_weight(base, 0.3)}));
    ASSERT_TRUE(s);
    ASSERT_TRUE(s->tick(5, false));
  }
  auto back = EditSession::open(tmpl(), fresh / "photo.jpg");
  ASSERT_TRUE(back);
  EXPECT_TRUE(back->recovered());
  EXPECT_EQ(au26(*back), 0.3);
}

TEST(EditSession, CorruptRecoveryFileIsIgnoredWithANote) {
  testing::ScratchDir dir;
  const FaceEdit base = posed_edit(CameraModel::kPinhole);
  ASSERT_TRUE(schema::write_annotation(dir / "photo.avateer.json", make_annotation({base})));
  std::ofstream(dir / "photo.avateer.json.recovery") << "{\"format\": \"avateer.annotation\", \"vers";
  auto s = EditSession::open(tmpl(), dir / "photo.jpg");
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_FALSE(s->recovered());
  EXPECT_FALSE(s->dirty());
  EXPECT_NE(s->recovery_note().find("photo.avateer.json.recovery"), std::string::npos) << s->recovery_note();
  EXPECT_EQ(s->face(0), edit_from_face(tmpl(), make_annotation({base}).faces[0]).value());
}

TEST(EditSession, CorruptOrForeignAnnotationFailsNamingTheFile) {
  testing::ScratchDir dir;
  const fs::path path = dir / "photo.avateer.json";
  std::ofstream(path) << "not json";
  auto s = EditSession::open(tmpl(), dir / "photo.jpg");
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find(path.string()), std::string::npos) << s.error().message();

  schema::Annotation other = make_annotation({});
  other.template_ref = {"ibug68", 68};
  ASSERT_TRUE(schema::write_annotation(path, other));
  auto foreign = EditSession::open(tmpl(), dir / "photo.jpg");
  ASSERT_FALSE(foreign);
  EXPECT_EQ(foreign.error().source(), path.string());
  EXPECT_EQ(foreign.error().field(), "template.vertex_count");
}

}  // namespace
}  // namespace avateer::annotator
