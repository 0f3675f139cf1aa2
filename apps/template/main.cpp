// avateer-template: makes and inspects face templates.
//   avateer-template generate OUT.glb                 the default template: OUT.glb + OUT.manifest.json
//   avateer-template generate OUT.glb --from MESH_OR_MANIFEST [--mesh FILE]
//                                                     that template with the generated blendshape set
//   avateer-template inspect MESH_OR_MANIFEST [--json]
//   avateer-template preview MESH_OR_MANIFEST OUT.png [--pose YAW,PITCH,ROLL] [--weights NAME=VALUE ...]
// Wherever a template is asked for, a manifest or a mesh (.glb/.gltf/.obj) is accepted; a mesh
// alone uses <stem>.manifest.json beside it, or a manifest derived on the fly (symmetry computed,
// no semantic groups). --mesh FILE pairs a manifest with a mesh stored elsewhere.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "../common/cli.h"
#include "avateer/blendshapes/auto_blendshapes.h"
#include "avateer/blendshapes/default_template.h"
#include "avateer/blendshapes/symmetry.h"
#include "avateer/blendshapes/template_io.h"
#include "avateer/data_schema/files.h"
#include "preview.h"

namespace fs = std::filesystem;
using namespace avateer;

namespace {

using avateer::apps::fail;

// RMS distance between each paired vertex reflected in the plane n.p = d and its partner, as a
// fraction of the face's width along n (the definition of SymmetryResult::residual).
double map_residual(const Eigen::MatrixX3d& v, const std::vector<std::optional<int>>& map, const Eigen::Vector3d& n, double d) {
  const Eigen::VectorXd along = v * n;
  const double width = along.maxCoeff() - along.minCoeff();
  double sum = 0;
  int count = 0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (!map[i]) continue;
    const Eigen::Vector3d p = v.row(static_cast<Eigen::Index>(i)).transpose();
    const Eigen::Vector3d reflected = p - 2 * (n.dot(p) - d) * n;
    sum += (reflected - v.row(*map[i]).transpose()).squaredNorm();
    ++count;
  }
  return count > 0 && width > 0 ? std::sqrt(sum / count) / width : 0;
}

Result<face::FaceTemplate> load(const std::string& path, const std::string& mesh) {
  face::LoadOptions o;
  if (!mesh.empty()) o.mesh = fs::path(mesh);
  return face::load_template(path, o);
}

// Exit codes: 0 done, 1 an input or output failed, 2 a malformed argument, 3 no OpenGL context.
int generate_template(const fs::path& out, const std::string& from, const std::string& mesh) {
  face::FaceTemplate t;
  if (from.empty()) {
    t = face::generate_default_template();
  } else {
    auto base = load(from, mesh);
    if (!base) return fail(base.error());
    auto shaped = face::generate_blendshapes(*base);
    if (!shaped) {
      std::cerr << "avateer-template: " << from << ": " << shaped.error().message() << "\n";
      return 1;
    }
    t = std::move(shaped).value();
  }
  if (Status s = face::save_template(t, out); !s) return fail(s.error());
  std::cout << "wrote " << out.string() << " and " << schema::manifest_path_for_mesh(out).string() << ": " << t.vertex_count() << " vertices, "
            << t.triangles.rows() << " triangles, " << t.manifest.blendshapes.size() << " blendshapes\n";
  return 0;
}

int inspect(const face::FaceTemplate& t, bool json) {
  const int n = t.vertex_count();
  // Symmetry: the manifest's map (every loaded template has one unless derivation was off), and
  // the residual of that map about the mirror plane found by compute_symmetry.
  auto sym = face::compute_symmetry(t.neutral, t.triangles);
  const auto& map = t.manifest.symmetry.empty() && sym ? sym->map : t.manifest.symmetry;
  int paired = 0;
  for (const auto& m : map) paired += m.has_value();
  const double ratio = n > 0 ? static_cast<double>(paired) / n : 0;
  // No residual without a mirror plane or without a pair (null in JSON, "n/a" in text).
  std::optional<double> residual;
  if (sym && paired > 0) {
    residual = t.manifest.symmetry.empty() ? sym->residual : map_residual(t.neutral, t.manifest.symmetry, sym->plane_normal, sym->plane_offset);
  }
  nlohmann::ordered_json shapes = nlohmann::ordered_json::object();
  for (const char* g : {"anthropometric", "expression", "fap", "caricature"}) shapes[g] = nlohmann::ordered_json::array();
  for (const auto& b : t.manifest.blendshapes) shapes[schema::to_string(b.group)].push_back(b.name);
  nlohmann::ordered_json groups = nlohmann::ordered_json::object();
  for (const auto& [name, idx] : t.manifest.groups) groups[name] = idx.size();
  if (json) {
    nlohmann::ordered_json j;
    j["id"] = t.manifest.id;
    j["vertices"] = n;
    j["triangles"] = t.triangles.rows();
    j["units"] = t.manifest.units;
    j["groups"] = groups;
    j["symmetric_pairs_ratio"] = ratio;
    j["symmetry_residual"] = residual ? nlohmann::ordered_json(*residual) : nlohmann::ordered_json(nullptr);
    j["ibug68"] = !t.manifest.ibug68.empty();
    j["chin_anchor"] = t.manifest.chin_anchor ? nlohmann::ordered_json(*t.manifest.chin_anchor) : nlohmann::ordered_json(nullptr);
    j["blendshapes"] = shapes;
    std::cout << j.dump(1) << "\n";
    return 0;
  }
  std::cout << "template \"" << t.manifest.id << "\": " << n << " vertices, " << t.triangles.rows() << " triangles, units " << t.manifest.units
            << "\n";
  std::cout << "groups (" << groups.size() << "):";
  for (const auto& [name, count] : groups.items()) std::cout << " " << name << "(" << count << ")";
  std::cout << "\nsymmetry: " << paired << " of " << n << " vertices paired (" << ratio * 100 << "%), residual ";
  if (residual) {
    std::cout << *residual * 100 << "% of face width\n";
  } else {
    std::cout << "n/a\n";
  }
  std::cout << "68-point map: " << (t.manifest.ibug68.empty() ? "none" : "yes")
            << ", chin anchor: " << (t.manifest.chin_anchor ? std::to_string(*t.manifest.chin_anchor) : "none") << "\n";
  for (const auto& [group, names] : shapes.items()) {
    std::cout << group << " (" << names.size() << "):";
    for (const auto& name : names) std::cout << " " << name.get<std::string>();
    std::cout << "\n";
  }
  return 0;
}

int preview(const face::FaceTemplate& t, const fs::path& out, const std::string& pose, const std::vector<std::string>& weights, int size,
            bool wireframe) {
  apps::PreviewOptions o;
  o.width = o.height = size;
  o.wireframe = wireframe;
  if (!pose.empty()) {
    double y = 0, p = 0, r = 0;
    char c1 = 0, c2 = 0;
    std::istringstream in(pose);
    if (!(in >> y >> c1 >> p >> c2 >> r) || c1 != ',' || c2 != ',') {
      std::cerr << "avateer-template: --pose: expected YAW,PITCH,ROLL in degrees, found \"" << pose << "\"\n";
      return 2;
    }
    o.yaw_deg = y;
    o.pitch_deg = p;
    o.roll_deg = r;
  }
  for (const std::string& w : weights) {
    const auto eq = w.find('=');
    char* end = nullptr;
    const double v = eq == std::string::npos ? 0 : std::strtod(w.c_str() + eq + 1, &end);
    if (eq == std::string::npos || end == w.c_str() + eq + 1 || *end != '\0') {
      std::cerr << "avateer-template: --weights: expected NAME=VALUE, found \"" << w << "\"\n";
      return 2;
    }
    o.weights[w.substr(0, eq)] = v;
  }
  auto image = apps::render_preview(t, o);
  if (!image && image.error().kind() == ErrorKind::kUnsupported) {
    std::cerr << "avateer-template: no OpenGL context: " << image.error().message() << "\n";
    return 3;
  }
  if (!image) return fail(image.error());
  std::vector<unsigned char> png;
  cv::imencode(".png", *image, png);
  if (Status s = schema::write_file_atomic(out, std::string_view(reinterpret_cast<const char*>(png.data()), png.size())); !s) return fail(s.error());
  std::cout << "wrote " << out.string() << " (" << size << "x" << size << ")\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"avateer-template: make and inspect face templates"};
  app.require_subcommand(1);
  std::string out, path, mesh, pose, png, from;
  bool json = false, wireframe = false;
  int size = 512;
  std::vector<std::string> weights;
  auto* gen =
      app.add_subcommand("generate", "Write the default template (or, --from, another with generated blendshapes): OUT.glb and OUT.manifest.json");
  gen->add_option("out", out, "The .glb to write")->required();
  gen->add_option("--from", from, "A template with semantic groups (manifest or mesh): add the generated shape set to it");
  gen->add_option("--mesh", mesh, "With --from: the mesh of the given manifest, when it is not where the manifest says");
  auto* ins = app.add_subcommand("inspect", "Vertices, groups, symmetry and blendshapes of a template");
  ins->add_option("template", path, "A manifest or a mesh (.glb, .gltf, .obj)")->required();
  ins->add_option("--mesh", mesh, "The mesh of the given manifest, when it is not where the manifest says");
  ins->add_flag("--json", json, "One JSON object on stdout");
  auto* pre = app.add_subcommand("preview", "Render the template offscreen to a PNG");
  pre->add_option("template", path, "A manifest or a mesh (.glb, .gltf, .obj)")->required();
  pre->add_option("out", png, "The PNG to write")->required();
  pre->add_option("--mesh", mesh, "The mesh of the given manifest, when it is not where the manifest says");
  pre->add_option("--pose", pose, "YAW,PITCH,ROLL in degrees (yaw > 0 turns the face to its own left)");
  pre->add_option("--weights", weights, "Blendshape weights, NAME=VALUE ...");
  pre->add_option("--size", size, "Width and height in pixels")->check(CLI::Range(16, 4096));
  pre->add_flag("--wireframe", wireframe, "Draw the triangle edges too");
  CLI11_PARSE(app, argc, argv);

  if (*gen) return generate_template(out, from, mesh);
  auto t = load(path, mesh);
  if (!t) return fail(t.error());
  if (*ins) return inspect(*t, json);
  return preview(*t, png, pose, weights, size, wireframe);
}
