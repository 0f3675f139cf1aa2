#include "avateer/data_schema/dataset.h"

#include <algorithm>
#include <random>
#include <set>

#include "avateer/data_schema/files.h"
#include "json_in.h"

namespace avateer::schema {
namespace {

using detail::JsonIn;
using nlohmann::ordered_json;

Error invalid(const std::string& field, const std::string& what) { return Error(ErrorKind::kInvalid, "", field, what); }

}  // namespace

const char* to_string(Split s) { return s == Split::kTrain ? "train" : "test"; }

Split DatasetManifest::split_of(const DatasetItem& item) const {
  const auto it = split.find(item.group);
  return it == split.end() ? Split::kTrain : it->second;
}

std::vector<const DatasetItem*> DatasetManifest::items_in(Split s) const {
  std::vector<const DatasetItem*> out;
  for (const DatasetItem& it : items) {
    if (split_of(it) == s) out.push_back(&it);
  }
  return out;
}

Status validate(const DatasetManifest& d) {
  if (d.name.empty()) return invalid("name", "empty");
  if (d.landmark_scheme.empty()) return invalid("landmark_scheme", "empty");
  if (d.items.size() > kMaxDatasetItems) return Error(ErrorKind::kTooLarge, "", "items", "too many items");
  std::set<std::pair<std::string, int>> seen;
  std::set<std::string> groups;
  for (std::size_t k = 0; k < d.items.size(); ++k) {
    const DatasetItem& it = d.items[k];
    const std::string f = "items[" + std::to_string(k) + "]";
    if (it.image.empty()) return invalid(f + ".image", "empty");
    if (it.annotation.empty()) return invalid(f + ".annotation", "empty");
    if (it.group.empty()) return invalid(f + ".group", "empty");
    if (it.face < 0) return invalid(f + ".face", "negative");
    if (!seen.insert({it.image, it.face}).second)
      return invalid(f, "image \"" + it.image + "\" face " + std::to_string(it.face) + " is listed twice");
    if (!d.split.count(it.group)) return invalid(f + ".group", "group \"" + it.group + "\" is in neither split.train nor split.test");
    groups.insert(it.group);
  }
  for (const auto& [group, s] : d.split) {
    if (!groups.count(group)) return invalid(std::string("split.") + to_string(s), "group \"" + group + "\" has no items");
  }
  return Ok{};
}

std::vector<std::size_t> seeded_permutation(std::size_t n, std::uint64_t seed) {
  std::vector<std::size_t> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = i;
  std::uint64_t state = seed;
  auto next = [&state] {  // splitmix64
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  for (std::size_t i = n; i > 1; --i) std::swap(p[i - 1], p[next() % i]);
  return p;
}

std::map<std::string, Split> split_by_group(const std::vector<DatasetItem>& items, double test_fraction, std::uint64_t seed) {
  std::vector<std::string> groups;
  for (const DatasetItem& it : items) groups.push_back(it.group);
  std::sort(groups.begin(), groups.end());
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  const std::vector<std::size_t> order = seeded_permutation(groups.size(), seed);
  std::vector<std::string> shuffled;
  for (std::size_t i : order) shuffled.push_back(groups[i]);
  groups = std::move(shuffled);
  std::size_t n_test = static_cast<std::size_t>(std::llround(std::clamp(test_fraction, 0.0, 1.0) * static_cast<double>(groups.size())));
  if (groups.size() >= 2 && test_fraction > 0) n_test = std::clamp<std::size_t>(n_test, 1, groups.size() - 1);
  std::map<std::string, Split> out;
  for (std::size_t i = 0; i < groups.size(); ++i) out[groups[i]] = i < n_test ? Split::kTest : Split::kTrain;
  return out;
}

Result<DatasetManifest> parse_dataset(std::string_view text, const std::string& source) {
  auto parsed = detail::read_json<DatasetManifest>(text, source, [](const JsonIn& in) {
    in.expect_format(kDatasetFormat, kDatasetVersion);
    in.object({"format", "version", "name", "landmark_scheme", "items", "split"});
    DatasetManifest d;
    d.name = in["name"].string(256);
    d.landmark_scheme = in["landmark_scheme"].string(64);
    const JsonIn items = in["items"];
    const std::size_t n = items.array(0, kMaxDatasetItems);
    for (std::size_t k = 0; k < n; ++k) {
      const JsonIn e = items.at(k);
      e.object({"image", "annotation", "face", "group"});
      DatasetItem it;
      it.image = e["image"].string(4096);
      it.annotation = e["annotation"].string(4096);
      if (auto f = e.optional("face")) it.face = static_cast<int>(f->integer(0, 999));
      it.group = e["group"].string(256);
      d.items.push_back(std::move(it));
    }
    const JsonIn split = in["split"];
    split.object({"train", "test"});
    for (Split s : {Split::kTrain, Split::kTest}) {
      const JsonIn list = split[to_string(s)];
      const std::size_t ng = list.array(0, kMaxDatasetItems);
      for (std::size_t g = 0; g < ng; ++g) {
        const std::string group = list.at(g).string(256);
        if (!d.split.emplace(group, s).second) list.at(g).fail("group \"" + group + "\" is listed twice (in train and test, or twice in one)");
      }
    }
    return d;
  });
  if (!parsed) return parsed;
  if (Status s = validate(parsed.value()); !s) return s.error().with_source(source);
  return parsed;
}

Result<DatasetManifest> read_dataset(const std::filesystem::path& path) {
  auto text = read_file(path, kMaxTextFileBytes);
  if (!text) return text.error();
  return parse_dataset(text.value(), path.string());
}

Result<std::string> format_dataset(const DatasetManifest& d) {
  if (Status s = validate(d); !s) return s.error();
  ordered_json j;
  j["format"] = kDatasetFormat;
  j["version"] = kDatasetVersion;
  j["name"] = d.name;
  j["landmark_scheme"] = d.landmark_scheme;
  ordered_json items = ordered_json::array();
  for (const DatasetItem& it : d.items) {
    ordered_json e = {{"image", it.image}, {"annotation", it.annotation}};
    if (it.face != 0) e["face"] = it.face;
    e["group"] = it.group;
    items.push_back(e);
  }
  j["items"] = items;
  ordered_json train = ordered_json::array(), test = ordered_json::array();
  for (const auto& [group, s] : d.split) (s == Split::kTrain ? train : test).push_back(group);
  j["split"] = {{"train", train}, {"test", test}};
  return j.dump(1) + "\n";
}

Status write_dataset(const std::filesystem::path& path, const DatasetManifest& d) {
  auto text = format_dataset(d);
  if (!text) return text.error().with_source(path.string());
  return write_file_atomic(path, text.value());
}

}  // namespace avateer::schema
