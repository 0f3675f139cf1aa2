// generate_blendshapes (auto_blendshapes.h): builds every shape family member, mirrors the
// one-sided shapes, symmetrises the others, clears everything outside each declared region, and
// writes the morph targets and manifest entries, then the MPEG-4 FAP controls as combinations.
#include "avateer/blendshapes/auto_blendshapes.h"

#include <algorithm>
#include <set>

#include "auto_blendshapes_internal.h"

namespace avateer::face {
namespace {

using autoshape::Face;
using autoshape::Field;
using autoshape::Side;
using autoshape::Spec;

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "generate_blendshapes", field, what); }

// One MPEG-4 FAP control (ISO/IEC 14496-2 numbering) as a weighted sum of action units. For a
// sided control the parts get the control's side suffix.
struct Fap {
  const char* name;
  int number;  // the left (or only) FAP's number; the right one is number + 1
  bool sided;
  std::vector<std::pair<const char*, double>> parts;
};

const std::vector<Fap>& fap_table() {
  static const std::vector<Fap> table = {
      {"open_jaw", 3, false, {{"AU26", 1.0}, {"AU25", 0.5}}},
      {"stretch_cornerlip", 6, true, {{"AU20", 1.0}}},
      {"raise_cornerlip", 12, true, {{"AU12", 1.0}, {"AU20", -0.3}}},
      {"depress_chin", 18, false, {{"AU17", 1.0}}},
      {"close_t_eyelid", 19, true, {{"AU45", 1.0}}},
      {"close_b_eyelid", 21, true, {{"AU7", 1.0}}},
      {"raise_i_eyebrow", 31, true, {{"AU1", 1.0}}},
      {"raise_m_eyebrow", 33, true, {{"AU1", 0.5}, {"AU2", 0.5}}},
      {"raise_o_eyebrow", 35, true, {{"AU2", 1.0}}},
      {"squeeze_eyebrow", 37, true, {{"AU4", 1.0}}},
      {"lift_cheek", 41, true, {{"AU6", 1.0}}},
      {"raise_nose", 63, false, {{"AU9", 1.0}}},
  };
  return table;
}

// delta_R[i] = S delta_L[sym(i)], S = diag(-1, 1, 1).
Field mirrored(const Face& f, const Field& d) {
  Field out(f.n, 3);
  for (int i = 0; i < f.n; ++i) {
    const int j = f.mirror[i];
    out.row(i) << -d(j, 0), d(j, 1), d(j, 2);
  }
  return out;
}

// (delta[i] + S delta[sym(i)]) / 2: exactly symmetric (both halves are computed from the same two
// numbers in the same order).
Field symmetrised(const Face& f, const Field& d) {
  Field out(f.n, 3);
  for (int i = 0; i < f.n; ++i) {
    const int j = f.mirror[i];
    out.row(i) << (d(i, 0) - d(j, 0)) / 2, (d(i, 1) + d(j, 1)) / 2, (d(i, 2) + d(j, 2)) / 2;
  }
  return out;
}

void clear_outside(const Face& f, Field& d, const std::vector<std::string>& region) {
  const autoshape::Mask m = f.region(region);
  for (int i = 0; i < f.n; ++i) {
    if (!m[i]) d.row(i).setZero();
  }
}

std::vector<std::string> mirror_region(const std::vector<std::string>& region) {
  std::vector<std::string> out;
  for (const std::string& g : region) out.push_back(autoshape::mirror_group_name(g));
  return out;
}

}  // namespace

Result<FaceTemplate> generate_blendshapes(const FaceTemplate& base, const BlendshapeOptions& options) {
  if (options.caricature_smoothing < 1 || options.caricature_smoothing > 1000) {
    return invalid("options.caricature_smoothing", "expected 1..1000 passes, found " + std::to_string(options.caricature_smoothing));
  }
  if (options.faps && !options.expressions)
    return invalid("options.faps", "the FAP controls combine the expression shapes: enable options.expressions");
  if (Status s = validate(base); !s) return s.error().with_source("generate_blendshapes: " + s.error().source());
  Result<Face> read = autoshape::read_face(base);
  if (!read) return read.error();
  const Face& f = *read;
  const bool can_mirror = !f.mirror.empty();

  std::vector<Spec> specs;
  if (options.anthropometric) specs = autoshape::anthropometric_specs();
  if (options.expressions) {
    std::vector<Spec> au = autoshape::action_unit_specs();
    specs.insert(specs.end(), au.begin(), au.end());
  }
  if (options.caricature) specs.push_back(autoshape::caricature_spec(options.caricature_smoothing));

  FaceTemplate out = base;
  if (!options.keep_existing) {
    out.morphs.clear();
    out.manifest.blendshapes.clear();
  }
  std::set<std::string> taken;
  for (const auto& b : out.manifest.blendshapes) taken.insert(b.name);
  auto add = [&](const std::string& name, schema::BlendshapeGroup group, const std::vector<std::string>& region, Field d) {
    clear_outside(f, d, region);
    out.manifest.blendshapes.push_back({name, group, region, {}});
    out.morphs.push_back({name, std::move(d)});
    taken.insert(name);
  };
  std::map<std::string, std::vector<std::string>> regions;  // of every shape a FAP may combine
  for (const auto& b : out.manifest.blendshapes) {
    if (b.combination.empty()) regions[b.name] = b.region;
  }
  for (const Spec& spec : specs) {
    if (spec.sided) {
      const std::string left = spec.name + "_L", right = spec.name + "_R";
      if (taken.count(left) || taken.count(right)) continue;
      Field dl = spec.build(f, Side::kLeft);
      clear_outside(f, dl, spec.region);
      Field dr = can_mirror ? mirrored(f, dl) : spec.build(f, Side::kRight);
      const std::vector<std::string> region_r = mirror_region(spec.region);
      add(left, spec.group, spec.region, std::move(dl));
      add(right, spec.group, region_r, std::move(dr));
      regions[left] = spec.region;
      regions[right] = region_r;
    } else {
      if (taken.count(spec.name)) continue;
      Field d = spec.build(f, Side::kLeft);
      if (can_mirror) d = symmetrised(f, d);
      add(spec.name, spec.group, spec.region, std::move(d));
      regions[spec.name] = spec.region;
    }
  }

  if (options.faps) {
    for (const Fap& fap : fap_table()) {
      for (const char* suffix : fap.sided ? std::vector<const char*>{"_L", "_R"} : std::vector<const char*>{""}) {
        const std::string name = std::string(fap.name) + suffix;
        schema::BlendshapeInfo info{name, schema::BlendshapeGroup::kFap, {}, {}};
        bool complete = !taken.count(name);
        for (const auto& [part, w] : fap.parts) {
          const std::string p = std::string(part) + suffix;
          const auto r = regions.find(p);
          if (r == regions.end()) {
            complete = false;
            break;
          }
          info.combination[p] = w;
          for (const std::string& g : r->second) {
            if (std::find(info.region.begin(), info.region.end(), g) == info.region.end()) info.region.push_back(g);
          }
        }
        if (!complete) continue;
        out.manifest.blendshapes.push_back(std::move(info));
        taken.insert(name);
      }
    }
  }
  if (Status s = validate(out); !s) return s.error().with_source("generate_blendshapes (result)");
  return out;
}

}  // namespace avateer::face
