// What the blendshape generator reads off a template (auto_blendshapes.h): the mesh graph, the
// groups as masks, the eye and mouth openings (boundary loops inside the lid / lip groups), and
// the anchor points, from ibug68 where the template has it and from the groups otherwise. Also the
// field primitives every shape is made of.
#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <set>

#include "auto_blendshapes_internal.h"
#include "avateer/blendshapes/semantic_groups.h"

namespace avateer::face::autoshape {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "generate_blendshapes", field, what); }

std::string side_name(std::string_view left_name, Side s) { return s == Side::kLeft ? std::string(left_name) : mirror_group_name(left_name); }

// Connected components of the boundary edges (edges of one triangle only): the mesh's holes and
// outer rim, as vertex lists.
std::vector<std::vector<int>> boundary_components(const FaceTemplate& t, std::vector<std::vector<int>>& rim) {
  std::map<std::pair<int, int>, int> count;
  for (Eigen::Index f = 0; f < t.triangles.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int a = t.triangles(f, c), b = t.triangles(f, (c + 1) % 3);
      ++count[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::map<int, std::vector<int>> next;
  rim.assign(t.vertex_count(), {});
  for (const auto& [e, k] : count) {
    if (k != 1) continue;
    next[e.first].push_back(e.second);
    next[e.second].push_back(e.first);
    rim[e.first].push_back(e.second);
    rim[e.second].push_back(e.first);
  }
  std::set<int> seen;
  std::vector<std::vector<int>> out;
  for (const auto& [start, unused] : next) {
    if (seen.count(start)) continue;
    std::vector<int> comp, stack = {start};
    seen.insert(start);
    while (!stack.empty()) {
      const int a = stack.back();
      stack.pop_back();
      comp.push_back(a);
      for (int b : next[a]) {
        if (seen.insert(b).second) stack.push_back(b);
      }
    }
    std::sort(comp.begin(), comp.end());
    out.push_back(std::move(comp));
  }
  return out;
}

std::vector<int> members(const Mask& m) {
  std::vector<int> out;
  for (int i = 0; i < static_cast<int>(m.size()); ++i) {
    if (m[i]) out.push_back(i);
  }
  return out;
}

// The opening between an upper and a lower group: the boundary component with the most vertices
// in either; its vertices in only the upper group are the upper margin, in only the lower group
// the lower margin. Without such a hole (a mesh closed over the eye or the mouth), the vertices of
// each group that share an edge with the other group (and are not in both); failing that, the
// lowest vertices of the upper group and the highest of the lower group, in 8 bins along x.
Opening find_opening(const Face& f, const std::vector<std::vector<int>>& loops, const Mask& up, const Mask& low) {
  Opening o;
  const std::vector<int>* best = nullptr;
  int best_count = 0;
  for (const auto& loop : loops) {
    int c = 0;
    for (int i : loop) c += (up[i] || low[i]) ? 1 : 0;
    if (c > best_count) {
      best_count = c;
      best = &loop;
    }
  }
  std::vector<int> ends_pool;
  if (best && best_count >= 3) {
    for (int i : *best) {
      if (up[i] && !low[i]) o.upper.push_back(i);
      if (low[i] && !up[i]) o.lower.push_back(i);
      if (up[i] || low[i]) ends_pool.push_back(i);
    }
    o.from_loop = !o.upper.empty() && !o.lower.empty();
  }
  if (!o.from_loop) {
    o.upper.clear();
    o.lower.clear();
    ends_pool.clear();
    auto extremes = [&](const Mask& g, bool lowest) {
      std::vector<int> m = members(g);
      if (m.empty()) return std::vector<int>{};
      double x0 = f.v(m[0], 0), x1 = x0;
      for (int i : m) {
        x0 = std::min(x0, f.v(i, 0));
        x1 = std::max(x1, f.v(i, 0));
      }
      constexpr int kBins = 8;
      std::vector<int> pick(kBins, -1);
      for (int i : m) {
        const int b = std::min(kBins - 1, static_cast<int>((f.v(i, 0) - x0) / std::max(x1 - x0, 1e-12) * kBins));
        if (pick[b] < 0 || (lowest ? f.v(i, 1) < f.v(pick[b], 1) : f.v(i, 1) > f.v(pick[b], 1))) pick[b] = i;
      }
      std::vector<int> out;
      for (int i : pick) {
        if (i >= 0) out.push_back(i);
      }
      return out;
    };
    auto touching = [&](const Mask& g, const Mask& other) {
      std::vector<int> out;
      for (int i = 0; i < f.n; ++i) {
        if (!g[i] || other[i]) continue;
        for (const auto& [j, len] : f.edges[i]) {
          if (other[j] && !g[j]) {
            out.push_back(i);
            break;
          }
        }
      }
      return out;
    };
    o.upper = touching(up, low);
    o.lower = touching(low, up);
    if (o.upper.empty() || o.lower.empty()) {
      o.upper = extremes(up, true);
      o.lower = extremes(low, false);
    }
    ends_pool = o.upper;
    ends_pool.insert(ends_pool.end(), o.lower.begin(), o.lower.end());
  }
  auto by_x = [&](int a, int b) { return f.v(a, 0) < f.v(b, 0) || (f.v(a, 0) == f.v(b, 0) && a < b); };
  std::sort(o.upper.begin(), o.upper.end(), by_x);
  std::sort(o.lower.begin(), o.lower.end(), by_x);
  if (!ends_pool.empty()) {
    o.ends[0] = f.at(*std::min_element(ends_pool.begin(), ends_pool.end(), by_x));
    o.ends[1] = f.at(*std::max_element(ends_pool.begin(), ends_pool.end(), by_x));
  }
  return o;
}

// The group vertex nearest to (x, y) in the frontal projection.
int nearest_in(const Face& f, const Mask& g, double x, double y) {
  int best = -1;
  double bd = kInfinity;
  for (int i = 0; i < f.n; ++i) {
    if (!g[i]) continue;
    const double d = std::hypot(f.v(i, 0) - x, f.v(i, 1) - y);
    if (d < bd) {
      bd = d;
      best = i;
    }
  }
  return best;
}

// The group vertex maximising score(i).
template <class Score>
int argmax_in(const Face& f, const Mask& g, Score score) {
  int best = -1;
  double bs = -kInfinity;
  for (int i = 0; i < f.n; ++i) {
    if (!g[i]) continue;
    const double s = score(i);
    if (best < 0 || s > bs) {
      bs = s;
      best = i;
    }
  }
  return best;
}

}  // namespace

std::string mirror_group_name(std::string_view name) {
  if (name.rfind("left_", 0) == 0) return "right_" + std::string(name.substr(5));
  if (name.rfind("right_", 0) == 0) return "left_" + std::string(name.substr(6));
  return std::string(name);
}

std::vector<std::string> both_sides(std::initializer_list<std::string_view> left) {
  std::vector<std::string> out;
  for (std::string_view g : left) {
    out.emplace_back(g);
    if (mirror_group_name(g) != g) out.push_back(mirror_group_name(g));
  }
  return out;
}

Mask Face::region(const std::vector<std::string>& names) const {
  Mask m(n, 0);
  for (const std::string& name : names) {
    const Mask& g = group(name);
    for (int i = 0; i < n; ++i) m[i] = m[i] || g[i];
  }
  return m;
}

Weights1 Face::distance_from(const Mask& sources, const Mask* within) const {
  Weights1 d(n, kInfinity);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (int i = 0; i < n; ++i) {
    if (sources[i]) {
      d[i] = 0;
      queue.push({0.0, i});
    }
  }
  while (!queue.empty()) {
    const auto [di, i] = queue.top();
    queue.pop();
    if (di > d[i]) continue;
    for (const auto& [j, len] : edges[i]) {
      if (within && !(*within)[j]) continue;
      if (di + len < d[j]) {
        d[j] = di + len;
        queue.push({d[j], j});
      }
    }
  }
  return d;
}

Weights1 Face::taper(const Mask& region, double width) const {
  Mask outside(n, 0);
  for (int i = 0; i < n; ++i) outside[i] = !region[i];
  const Weights1 d = distance_from(outside);
  Weights1 w(n);
  for (int i = 0; i < n; ++i) w[i] = region[i] ? smoothstep01(d[i] / width) : 0.0;
  return w;
}

Weights1 Face::margin_weight(const std::vector<int>& margin, const Mask& g) const {
  Mask src(n, 0), outside(n, 0);
  for (int i : margin) src[i] = 1;
  for (int i = 0; i < n; ++i) outside[i] = !g[i];
  const Weights1 dm = distance_from(src, &g), dout = distance_from(outside);
  Weights1 w(n, 0.0);
  for (int i = 0; i < n; ++i) {
    if (!g[i] || !std::isfinite(dm[i])) continue;
    w[i] = std::isfinite(dout[i]) ? smoothstep01(dout[i] / (dout[i] + dm[i])) : 1.0;
  }
  return w;
}

double falloff(double r, double radius) {
  if (r >= radius) return 0;
  const double s = 1 - (r / radius) * (r / radius);
  return s * s * s;
}

double smoothstep01(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

Field radial(const Face& f, const Eigen::Vector3d& centre, double radius, const Eigen::Vector3d& d, double below) {
  Field out = Field::Zero(f.n, 3);
  for (int i = 0; i < f.n; ++i) {
    Eigen::Vector3d r = f.at(i) - centre;
    if (r.y() < 0) r.y() *= below;
    const double w = falloff(r.norm(), radius);
    if (w > 0) out.row(i) = w * d.transpose();
  }
  return out;
}

Eigen::Vector3d margin_point(const Face& f, const Opening& o, bool upper, double x) {
  const std::vector<int>& m = upper ? o.upper : o.lower;
  std::vector<std::pair<double, Eigen::Vector3d>> pts = {{o.ends[0].x(), o.ends[0]}};
  for (int i : m) pts.emplace_back(f.v(i, 0), f.at(i));
  pts.emplace_back(o.ends[1].x(), o.ends[1]);
  if (x <= pts.front().first) return pts.front().second;
  for (std::size_t k = 1; k < pts.size(); ++k) {
    if (x == pts[k].first) return pts[k].second;  // exactly a margin vertex
    if (x < pts[k].first) {
      const double span = pts[k].first - pts[k - 1].first;
      const double t = span > 0 ? (x - pts[k - 1].first) / span : 1.0;
      return pts[k - 1].second + t * (pts[k].second - pts[k - 1].second);
    }
  }
  return pts.back().second;
}

Field extend_margin(const Face& f, const Opening& o, bool upper, const std::vector<Eigen::Vector3d>& deltas, const Mask& g) {
  const std::vector<int>& m = upper ? o.upper : o.lower;
  std::vector<std::pair<double, Eigen::Vector3d>> pts = {{o.ends[0].x(), Eigen::Vector3d::Zero()}};
  for (std::size_t k = 0; k < m.size(); ++k) pts.emplace_back(f.v(m[k], 0), deltas[k]);
  pts.emplace_back(o.ends[1].x(), Eigen::Vector3d::Zero());
  auto at_x = [&](double x) -> Eigen::Vector3d {
    if (x <= pts.front().first || x >= pts.back().first) return Eigen::Vector3d::Zero();
    for (std::size_t k = 1; k < pts.size(); ++k) {
      if (x <= pts[k].first) {
        const double span = pts[k].first - pts[k - 1].first;
        const double t = span > 0 ? (x - pts[k - 1].first) / span : 1.0;
        return pts[k - 1].second + t * (pts[k].second - pts[k - 1].second);
      }
    }
    return Eigen::Vector3d::Zero();
  };
  const Weights1 w = f.margin_weight(m, g);
  Field out = Field::Zero(f.n, 3);
  for (int i = 0; i < f.n; ++i) {
    if (w[i] > 0) out.row(i) = w[i] * at_x(f.v(i, 0)).transpose();
  }
  for (std::size_t k = 0; k < m.size(); ++k) out.row(m[k]) = deltas[k].transpose();  // exact on the margin
  return out;
}

void scale_rows(Field& field, const Weights1& w) {
  for (int i = 0; i < static_cast<int>(w.size()); ++i) field.row(i) *= w[i];
}

Result<Face> read_face(const FaceTemplate& t) {
  Face f;
  f.v = t.neutral;
  f.n = t.vertex_count();
  if (t.triangles.rows() == 0) return invalid("triangles", "the template has no triangles; the shapes are spread over its surface");
  for (std::string_view name : groups::kRequired) {
    auto it = t.manifest.groups.find(std::string(name));
    if (it == t.manifest.groups.end() || it->second.empty()) {
      return invalid("groups." + std::string(name), "missing or empty; generate_blendshapes needs every group of semantic_groups.h kRequired");
    }
  }
  for (const auto& [name, idx] : t.manifest.groups) {
    Mask m(f.n, 0);
    for (int i : idx) m[i] = 1;
    f.groups.emplace(name, std::move(m));
  }
  // The graph: each undirected edge once per direction, in a fixed order.
  std::vector<std::set<int>> nb(f.n);
  for (Eigen::Index k = 0; k < t.triangles.rows(); ++k) {
    for (int c = 0; c < 3; ++c) {
      const int a = t.triangles(k, c), b = t.triangles(k, (c + 1) % 3);
      if (a == b) continue;
      nb[a].insert(b);
      nb[b].insert(a);
    }
  }
  f.normals = Eigen::MatrixX3d::Zero(f.n, 3);
  for (Eigen::Index k = 0; k < t.triangles.rows(); ++k) {
    const Eigen::Vector3d a = f.at(t.triangles(k, 0)), b = f.at(t.triangles(k, 1)), c = f.at(t.triangles(k, 2));
    const Eigen::RowVector3d area_normal = (b - a).cross(c - a).transpose();
    for (int c3 = 0; c3 < 3; ++c3) f.normals.row(t.triangles(k, c3)) += area_normal;
  }
  for (int i = 0; i < f.n; ++i) {
    const double len = f.normals.row(i).norm();
    if (len > 0) f.normals.row(i) /= len;
  }
  f.edges.resize(f.n);
  for (int i = 0; i < f.n; ++i) {
    for (int j : nb[i]) f.edges[i].emplace_back(j, (f.v.row(i) - f.v.row(j)).norm());
  }
  // A complete symmetry map gives exact mirrors.
  bool complete = static_cast<int>(t.manifest.symmetry.size()) == f.n;
  for (const auto& s : t.manifest.symmetry) complete = complete && s.has_value();
  if (complete) {
    f.mirror.resize(f.n);
    for (int i = 0; i < f.n; ++i) f.mirror[i] = *t.manifest.symmetry[i];
  }

  const bool has68 = static_cast<int>(t.manifest.ibug68.size()) == schema::kIbug68Count;
  auto ib = [&](int k) { return f.at(t.manifest.ibug68[k]); };
  const auto loops = boundary_components(t, f.rim);

  // Eyes: openings, corners, centres; then the scale and the mid-plane.
  for (Side s : {Side::kLeft, Side::kRight}) {
    const int k = index(s);
    const Mask& up = f.group(side_name(groups::kLeftUpperLid, s));
    const Mask& low = f.group(side_name(groups::kLeftLowerLid, s));
    f.eye[k] = find_opening(f, loops, up, low);
    // ends[0] is at smaller x: the inner corner of the left eye, the outer corner of the right.
    f.eye_inner[k] = s == Side::kLeft ? f.eye[k].ends[0] : f.eye[k].ends[1];
    f.eye_outer[k] = s == Side::kLeft ? f.eye[k].ends[1] : f.eye[k].ends[0];
    if (has68) {  // the corners, and so the ends of the opening, from the 68-point map
      f.eye_inner[k] = ib(s == Side::kLeft ? 42 : 39);
      f.eye_outer[k] = ib(s == Side::kLeft ? 45 : 36);
      f.eye[k].ends[0] = s == Side::kLeft ? f.eye_inner[k] : f.eye_outer[k];
      f.eye[k].ends[1] = s == Side::kLeft ? f.eye_outer[k] : f.eye_inner[k];
    }
    f.eye_centre[k] = (f.eye_inner[k] + f.eye_outer[k]) / 2;
  }
  f.scale = (f.eye_centre[0] - f.eye_centre[1]).norm();
  if (!(f.eye_centre[0].x() > f.eye_centre[1].x()) || !(f.scale > 0)) {
    return invalid("groups.left_eye", "the left eye (centre x = " + std::to_string(f.eye_centre[0].x()) + ") must lie on +X of the right eye (x = " +
                                          std::to_string(f.eye_centre[1].x()) + "): the template is not in template space (+X the face's own left)");
  }
  const double L = f.scale;
  if (!f.mirror.empty()) {
    double sum = 0;
    for (int i = 0; i < f.n; ++i) sum += (f.v(i, 0) + f.v(f.mirror[i], 0)) / 2;
    f.x_mid = sum / f.n;
  } else {
    f.x_mid = (f.eye_centre[0].x() + f.eye_centre[1].x()) / 2;
  }
  auto outward_x = [&](int i, Side s) { return outward(s) * (f.v(i, 0) - f.x_mid); };
  auto near_midline = [&](const Mask& g) {
    Mask m = g;
    for (int i = 0; i < f.n; ++i) m[i] = m[i] && std::abs(f.v(i, 0) - f.x_mid) < 0.1 * L;
    return m;
  };

  // Brows: iBUG 22/26 (left inner/outer) and 21/17 (right); else a fifth of the way in from each
  // end of the group, at its mean height.
  for (Side s : {Side::kLeft, Side::kRight}) {
    const int k = index(s);
    const Mask& g = f.group(side_name(groups::kLeftBrow, s));
    if (has68) {
      f.brow_inner[k] = ib(s == Side::kLeft ? 22 : 21);
      f.brow_outer[k] = ib(s == Side::kLeft ? 26 : 17);
    } else {
      double lo = kInfinity, hi = -kInfinity, ys = 0;
      int count = 0;
      for (int i = 0; i < f.n; ++i) {
        if (!g[i]) continue;
        lo = std::min(lo, outward_x(i, s));
        hi = std::max(hi, outward_x(i, s));
        ys += f.v(i, 1);
        ++count;
      }
      ys /= count;
      const double o = outward(s);
      f.brow_inner[k] = f.at(nearest_in(f, g, f.x_mid + o * (lo + 0.2 * (hi - lo)), ys));
      f.brow_outer[k] = f.at(nearest_in(f, g, f.x_mid + o * (lo + 0.8 * (hi - lo)), ys));
    }
    const Eigen::Vector3d mid = (f.brow_inner[k] + f.brow_outer[k]) / 2;
    f.brow_centre[k] = f.at(nearest_in(f, g, mid.x(), mid.y()));
  }

  // Mouth: the opening between the lips, its outer corners (iBUG 54 / 48, else the opening's ends).
  f.mouth = find_opening(f, loops, f.group(groups::kUpperLip), f.group(groups::kLowerLip));
  if (has68) {  // the inner lip corners end the opening
    f.mouth.ends[0] = ib(60);
    f.mouth.ends[1] = ib(64);
  }
  f.mouth_corner[0] = has68 ? ib(54) : f.mouth.ends[1];
  f.mouth_corner[1] = has68 ? ib(48) : f.mouth.ends[0];
  f.mouth_width = (f.mouth_corner[0] - f.mouth_corner[1]).norm();
  if (!(f.mouth_width > 0.1 * L)) {
    return invalid("groups.upper_lip", "the mouth corners found are " + std::to_string(f.mouth_width) +
                                           " apart, less than a tenth of the eye distance: the lip groups do not outline a mouth");
  }

  // Nose: nasion (27), tip (30), base (33), wings (35 / 31); else from the nose group.
  const Mask& nose = f.group(groups::kNose);
  const Mask nose_mid = near_midline(nose);
  const bool nose_mid_ok = std::any_of(nose_mid.begin(), nose_mid.end(), [](char c) { return c != 0; });
  const Mask& nm = nose_mid_ok ? nose_mid : nose;
  f.nose_tip = has68 ? ib(30) : f.at(argmax_in(f, nose, [&](int i) { return f.v(i, 2); }));
  f.nasion = has68 ? ib(27) : f.at(argmax_in(f, nm, [&](int i) { return f.v(i, 1); }));
  f.nose_base = has68 ? ib(33) : f.at(argmax_in(f, nm, [&](int i) { return -f.v(i, 1); }));
  for (Side s : {Side::kLeft, Side::kRight}) {
    f.nose_wing[index(s)] = has68 ? ib(s == Side::kLeft ? 35 : 31)
                                  : f.at(argmax_in(f, nose, [&](int i) { return f.v(i, 1) < f.nose_tip.y() ? outward_x(i, s) : -kInfinity; }));
  }

  // Chin, jaw angles, cheekbones, the jaw joint.
  const Mask& chin = f.group(groups::kChin);
  f.chin = t.manifest.chin_anchor ? f.at(*t.manifest.chin_anchor) : f.at(argmax_in(f, chin, [&](int i) { return -f.v(i, 1); }));
  f.pogonion = f.at(argmax_in(f, chin, [&](int i) { return f.v(i, 2); }));
  const double eye_y = (f.eye_centre[0].y() + f.eye_centre[1].y()) / 2;
  const Mask& jaw = f.group(groups::kJaw);
  for (Side s : {Side::kLeft, Side::kRight}) {
    const int k = index(s);
    if (has68) {
      f.gonion[k] = ib(s == Side::kLeft ? 12 : 4);
    } else {
      const double top = f.chin.y() + 0.45 * (eye_y - f.chin.y());
      f.gonion[k] = f.at(argmax_in(f, jaw, [&](int i) { return f.v(i, 1) < top ? outward_x(i, s) : -kInfinity; }));
    }
    const Mask& cheek = f.group(side_name(groups::kLeftCheek, s));
    f.cheekbone[k] = f.at(nearest_in(f, cheek, f.eye_centre[k].x() + outward(s) * 0.15 * L, f.eye_centre[k].y() - 0.4 * L));
  }
  f.jaw_pivot = Eigen::Vector3d(f.x_mid, eye_y - 0.45 * L, f.pogonion.z() - 2.0 * L);
  return f;
}

}  // namespace avateer::face::autoshape
