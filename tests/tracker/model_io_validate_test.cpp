// validate(AsmModel) (model_io.h): every rule of the header's list breaks one model, and the error
// names the field; what the rules allow (M = 0, M = 2N, D = 2k, equal eigenvalues, JSON forms) passes.
#include <functional>
#include <limits>

#include "avateer/asm_core/model_io.h"
#include "model_io_fixtures.h"
#include "testing.h"

namespace avateer::asm_core {
namespace {

using fixtures::make_model;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// 9 landmarks, 3 modes, 2 levels; landmarks 2, 5, 8 are kPatch2d with model normals.
AsmModel base() { return make_model({.landmarks = 9, .modes = 3, .levels = 2, .dense = true, .seed = 41}); }

struct Rule {
  const char* name;
  std::function<void(AsmModel&)> change;
  std::string field;
  std::string what_part;
  ErrorKind kind = ErrorKind::kInvalid;
};

void set_inv_cov(ProfileModel& p, const Eigen::MatrixXd& m) { p.inv_covariance = m; }

TEST(AsmModelValidate, TheFixturesAreValid) {
  for (const AsmModel& m : {base(), make_model({.landmarks = 68}), make_model({.landmarks = 500, .modes = 30, .dense = true})}) {
    const Status s = validate(m);
    EXPECT_TRUE(s.ok()) << s.error().message();
  }
}

TEST(AsmModelValidate, EveryRuleNamesItsField) {
  const std::vector<Rule> rules = {
      // The shape model.
      {"odd mean size", [](AsmModel& m) { m.shape.mean.conservativeResize(17); }, "shape.mean", "17 values, expected 2N"},
      {"empty mean", [](AsmModel& m) { m.shape.mean.resize(0); }, "shape.mean", "0 values"},
      {"one landmark", [](AsmModel& m) { m.shape.mean = Eigen::VectorXd::Zero(2); }, "shape.mean", "N >= 2"},
      {"infinite mean", [](AsmModel& m) { m.shape.mean[0] = kInf; }, "shape.mean[0]", "inf"},
      {"mean not centred",
       [](AsmModel& m) {
         for (int i = 0; i < 9; ++i) m.shape.mean[2 * i] += 0.01;
       },
       "shape.mean", "centroid"},
      {"mean not unit RMS", [](AsmModel& m) { m.shape.mean *= 1.01; }, "shape.mean", "RMS radius"},
      {"eigenvectors of the wrong height", [](AsmModel& m) { m.shape.eigenvectors.conservativeResize(16, 3); }, "shape.eigenvectors",
       "expected 2N x M = 18 x 3"},
      {"fewer eigenvectors than eigenvalues", [](AsmModel& m) { m.shape.eigenvectors.conservativeResize(18, 2); }, "shape.eigenvectors", "18 x 2"},
      {"NaN eigenvector", [](AsmModel& m) { m.shape.eigenvectors(5, 1) = kNaN; }, "shape.eigenvectors", "(5, 1) is nan"},
      {"eigenvectors not unit", [](AsmModel& m) { m.shape.eigenvectors.col(2) *= 1.001; }, "shape.eigenvectors", "columns 2 and 2"},
      {"eigenvectors not orthogonal",
       [](AsmModel& m) { m.shape.eigenvectors.col(1) = (m.shape.eigenvectors.col(1) + m.shape.eigenvectors.col(0)).normalized(); },
       "shape.eigenvectors", "columns 1 and 0"},
      {"zero eigenvalue", [](AsmModel& m) { m.shape.eigenvalues[2] = 0; }, "shape.eigenvalues[2]", "> 0"},
      {"negative eigenvalue", [](AsmModel& m) { m.shape.eigenvalues[0] = -1; }, "shape.eigenvalues[0]", "> 0"},
      {"NaN eigenvalue", [](AsmModel& m) { m.shape.eigenvalues[1] = kNaN; }, "shape.eigenvalues[1]", "finite"},
      {"ascending eigenvalues", [](AsmModel& m) { m.shape.eigenvalues[2] = 1; }, "shape.eigenvalues[2]", "descending"},
      {"NaN clamp", [](AsmModel& m) { m.shape.clamp_sigmas = kNaN; }, "shape.clamp_sigmas", "finite"},
      {"negative clamp", [](AsmModel& m) { m.shape.clamp_sigmas = -3; }, "shape.clamp_sigmas", "> 0"},
      // The levels.
      {"infinite face radius", [](AsmModel& m) { m.face_radius = kInf; }, "face_radius", "finite"},
      {"negative face radius", [](AsmModel& m) { m.face_radius = -64; }, "face_radius", "> 0"},
      {"no levels", [](AsmModel& m) { m.levels.clear(); }, "levels", "expected 1..16"},
      {"17 levels", [](AsmModel& m) { m.levels.resize(17, m.levels[0]); }, "levels", "17 levels"},
      {"zero half length", [](AsmModel& m) { m.levels[1].half_length = 0; }, "levels[1].half_length", "1..1024"},
      {"search range too large", [](AsmModel& m) { m.levels[0].search_half_range = 1025; }, "levels[0].search_half_range", "1..1024"},
      {"zero patch half size", [](AsmModel& m) { m.levels[0].patch_half_size = 0; }, "levels[0].patch_half_size", "1..1024"},
      {"negative patch search range", [](AsmModel& m) { m.levels[1].patch_search_half_range = -2; }, "levels[1].patch_search_half_range", "1..1024"},
      {"NaN training cost", [](AsmModel& m) { m.levels[0].train_cost_mean = kNaN; }, "levels[0].train_cost_mean", "finite"},
      {"kinds missing", [](AsmModel& m) { m.levels[1].kinds.pop_back(); }, "levels[1].kinds", "8 entries, expected N = 9"},
      {"profiles missing", [](AsmModel& m) { m.levels[0].profiles.pop_back(); }, "levels[0].profiles", "8 entries, expected N = 9"},
      {"unknown kind", [](AsmModel& m) { m.levels[0].kinds[3] = static_cast<ProfileKind>(0); }, "levels[0].kinds[3]", "value 0"},
      {"empty descriptor", [](AsmModel& m) { m.levels[0].profiles[1] = ProfileModel{}; }, "levels[0].profiles[1].mean", "0 values"},
      {"NaN profile mean", [](AsmModel& m) { m.levels[1].profiles[7].mean[2] = kNaN; }, "levels[1].profiles[7].mean[2]", "finite"},
      {"inverse covariance of the wrong size", [](AsmModel& m) { set_inv_cov(m.levels[0].profiles[0], Eigen::MatrixXd::Identity(6, 6)); },
       "levels[0].profiles[0].inv_covariance", "6 x 6, expected D x D = 7 x 7"},
      {"inverse covariance not square", [](AsmModel& m) { set_inv_cov(m.levels[0].profiles[0], Eigen::MatrixXd::Identity(7, 6)); },
       "levels[0].profiles[0].inv_covariance", "7 x 6"},
      {"infinite inverse covariance", [](AsmModel& m) { m.levels[1].profiles[3].inv_covariance(2, 2) = kInf; },
       "levels[1].profiles[3].inv_covariance", "(2, 2) is inf"},
      {"inverse covariance not symmetric", [](AsmModel& m) { m.levels[0].profiles[4].inv_covariance(3, 1) += 1e-15; },
       "levels[0].profiles[4].inv_covariance", "(3, 1)"},
      {"inverse covariance with a negative diagonal", [](AsmModel& m) { m.levels[0].profiles[4].inv_covariance(2, 2) = -1; },
       "levels[0].profiles[4].inv_covariance", "positive definite"},
      {"1D profile of 2k+2 values",
       [](AsmModel& m) {
         m.levels[0].profiles[0].mean.resize(8);  // half_length 3
         m.levels[0].profiles[0].mean.setZero();
         set_inv_cov(m.levels[0].profiles[0], Eigen::MatrixXd::Identity(8, 8));
       },
       "levels[0].profiles[0].mean", "expected 2k+1 = 7 or 2k = 6"},
      {"1D profiles of two sizes on one level",
       [](AsmModel& m) {
         m.levels[0].profiles[4].mean.resize(6);  // 2k, while the others have 2k+1
         m.levels[0].profiles[4].mean.setZero();
         set_inv_cov(m.levels[0].profiles[4], Eigen::MatrixXd::Identity(6, 6));
       },
       "levels[0].profiles[4].mean", "profiles[0] of the same kind has 7"},
      {"2D descriptors of two sizes on one level",
       [](AsmModel& m) {
         m.levels[1].profiles[8].mean = Eigen::VectorXd::Zero(3);
         set_inv_cov(m.levels[1].profiles[8], Eigen::MatrixXd::Identity(3, 3));
       },
       "levels[1].profiles[8].mean", "profiles[2] of the same kind"},
      // The landmarks.
      {"mirror missing", [](AsmModel& m) { m.landmarks.mirror.pop_back(); }, "landmarks.mirror", "8 entries"},
      {"mirror negative", [](AsmModel& m) { m.landmarks.mirror[4] = -1; }, "landmarks.mirror[4]", "expected 0..8"},
      {"mirror not an involution", [](AsmModel& m) { m.landmarks.mirror[4] = 3; }, "landmarks.mirror[4]", "mirror[3] = 5, expected 4"},
      {"neighbours missing", [](AsmModel& m) { m.landmarks.neighbours.pop_back(); }, "landmarks.neighbours", "8 entries"},
      {"half a contour",
       [](AsmModel& m) {
         m.landmarks.neighbours[2] = {-1, 4};
       },
       "landmarks.neighbours[2][0]", "or -1 with [1]"},
      {"neighbour past the end", [](AsmModel& m) { m.landmarks.neighbours[0][1] = 9; }, "landmarks.neighbours[0][1]", "9, expected 0..8"},
      {"neighbours the same",
       [](AsmModel& m) {
         m.landmarks.neighbours[1] = {3, 3};
       },
       "landmarks.neighbours[1]", "different"},
      {"model normals missing", [](AsmModel& m) { m.landmarks.model_normals.conservativeResize(8, 2); }, "landmarks.model_normals", "8 x 2"},
      {"NaN model normal", [](AsmModel& m) { m.landmarks.model_normals(0, 1) = kNaN; }, "landmarks.model_normals[0]", "finite"},
      {"model normal not unit", [](AsmModel& m) { m.landmarks.model_normals.row(5) *= 1.1; }, "landmarks.model_normals[5]", "unit"},
      {"model normal beside neighbours", [](AsmModel& m) { m.landmarks.model_normals.row(0) << 1, 0; }, "landmarks.model_normals[0]", "(0, 0)"},
      {"weights of the wrong count", [](AsmModel& m) { m.landmarks.weights.conservativeResize(10); }, "landmarks.weights", "10 values"},
      {"zero weight", [](AsmModel& m) { m.landmarks.weights[8] = 0; }, "landmarks.weights[8]", "> 0"},
      {"NaN weight", [](AsmModel& m) { m.landmarks.weights[1] = kNaN; }, "landmarks.weights[1]", "finite"},
      // The box, the template link, ibug68, the training options.
      {"no detector name", [](AsmModel& m) { m.box.detector.clear(); }, "box.detector", "0 bytes"},
      {"long detector name", [](AsmModel& m) { m.box.detector.assign(257, 'a'); }, "box.detector", "1..256"},
      {"non-ASCII detector name", [](AsmModel& m) { m.box.detector = "caf\xc3\xa9"; }, "box.detector", "printable ASCII"},
      {"NaN dx", [](AsmModel& m) { m.box.dx = kNaN; }, "box.dx", "finite"},
      {"infinite dy", [](AsmModel& m) { m.box.dy = -kInf; }, "box.dy", "finite"},
      {"zero scale", [](AsmModel& m) { m.box.scale = 0; }, "box.scale", "> 0"},
      {"template id with a slash", [](AsmModel& m) { m.template_link->id = "a/b"; }, "template_link.id", "not a valid id"},
      {"short manifest hash", [](AsmModel& m) { m.template_link->manifest_sha256.pop_back(); }, "template_link.manifest_sha256", "63 bytes"},
      {"ibug68 of 9", [](AsmModel& m) { m.ibug68 = {0, 1, 2, 3, 4, 5, 6, 7, 8}; }, "ibug68", "9 entries"},
      {"ibug68 out of range",
       [](AsmModel& m) {
         m = make_model({.landmarks = 68});
         m.ibug68[30] = 68;
       },
       "ibug68[30]", "68, expected 0..67"},
      {"ibug68 twice the same",
       [](AsmModel& m) {
         m = make_model({.landmarks = 68});
         m.ibug68[40] = 12;
       },
       "ibug68[40]", "also ibug68[12]"},
      {"training options too large", [](AsmModel& m) { m.training_options_json = "\"" + std::string(kMaxTrainingOptionsBytes, 'a') + "\""; },
       "training_options_json", "limit", ErrorKind::kTooLarge},
      {"training options too deep", [](AsmModel& m) { m.training_options_json = std::string(65, '[') + std::string(65, ']'); },
       "training_options_json", "nested deeper than 64"},
  };
  for (const Rule& rule : rules) {
    SCOPED_TRACE(rule.name);
    AsmModel m = base();
    ASSERT_TRUE(validate(m).ok());
    rule.change(m);
    const Status s = validate(m);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().kind(), rule.kind) << s.error().message();
    EXPECT_EQ(s.error().field(), rule.field) << s.error().message();
    EXPECT_TRUE(s.error().source().empty());
    EXPECT_NE(s.error().what().find(rule.what_part), std::string::npos) << s.error().message();
  }
}

TEST(AsmModelValidate, WhatTheRulesAllow) {
  const std::vector<std::pair<const char*, std::function<void(AsmModel&)>>> allowed = {
      {"no modes",
       [](AsmModel& m) {
         m.shape.eigenvectors.resize(18, 0);
         m.shape.eigenvalues.resize(0);
       }},
      {"equal eigenvalues", [](AsmModel& m) { m.shape.eigenvalues[1] = m.shape.eigenvalues[2] = m.shape.eigenvalues[0]; }},
      {"three landmarks, M = 2N", [](AsmModel& m) { m = make_model({.landmarks = 3, .modes = 6, .levels = 1, .patches = false}); }},
      {"16 levels", [](AsmModel& m) { m.levels.resize(16, m.levels[0]); }},
      {"no template", [](AsmModel& m) { m.template_link.reset(); }},
      {"no ibug68 map", [](AsmModel& m) { m.ibug68.clear(); }},
      {"no training options", [](AsmModel& m) { m.training_options_json.clear(); }},
      {"64 deep", [](AsmModel& m) { m.training_options_json = std::string(64, '[') + std::string(64, ']'); }},
  };
  for (const auto& [name, change] : allowed) {
    SCOPED_TRACE(name);
    AsmModel m = base();
    change(m);
    const Status s = validate(m);
    EXPECT_TRUE(s.ok()) << s.error().message();
  }
}

TEST(AsmModelValidate, TrainingOptionsAreOneJsonValue) {
  const std::vector<std::string> good = {"{}",
                                         "[]",
                                         " {\"a\": 1}\n",
                                         "0",
                                         "-0.5e+10",
                                         "\"text\"",
                                         "true",
                                         "null",
                                         R"({"a": [1, {"b": false}], "c": "\u00e9\ud83d\ude00"})",
                                         "\"caf\xc3\xa9 \xe2\x98\x95 \xf0\x9f\x98\x80\"",
                                         R"(["\"\\\/\b\f\n\r\t"])",
                                         "1E5",
                                         "[0, -0, 1.0, 12e-3]"};
  const std::vector<std::string> bad = {"{",
                                        "}",
                                        "[1,]",
                                        "{\"a\" 1}",
                                        "{a: 1}",
                                        "01",
                                        "1.",
                                        ".5",
                                        "-",
                                        "1e",
                                        "+1",
                                        "tru",
                                        "nul",
                                        "'a'",
                                        "\"a",
                                        "\"\\x\"",
                                        "\"\\u12\"",
                                        "\"\\ud800\"",
                                        "\"\\udc00\"",
                                        "\"\\ud800\\u0041\"",
                                        "\"\t\"",
                                        "\"\xc3\"",
                                        "\"\xc0\xaf\"",
                                        "\"\xed\xa0\x80\"",
                                        "\"\xf4\x90\x80\x80\"",
                                        "1 2",
                                        "{} x",
                                        std::string("[1]\0", 4),
                                        "NaN",
                                        "Infinity"};
  for (const std::string& text : good) {
    AsmModel m = base();
    m.training_options_json = text;
    const Status s = validate(m);
    EXPECT_TRUE(s.ok()) << text << ": " << s.error().message();
  }
  for (const std::string& text : bad) {
    AsmModel m = base();
    m.training_options_json = text;
    const Status s = validate(m);
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_EQ(s.error().field(), "training_options_json");
    EXPECT_NE(s.error().what().find("not JSON"), std::string::npos) << s.error().message();
  }
}

}  // namespace
}  // namespace avateer::asm_core
