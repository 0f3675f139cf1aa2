// Source photos from a crops.csv, and one fold assignment per dataset (folds.h).
#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include "avateer/data_schema/files.h"
#include "avateer/trainer/folds.h"

namespace fs = std::filesystem;

namespace avateer::trainer {
namespace {

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

std::string_view trim(std::string_view v) {
  while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.remove_prefix(1);
  while (!v.empty() && (v.back() == ' ' || v.back() == '\t' || v.back() == '\r')) v.remove_suffix(1);
  return v;
}

std::string source_photo_of(const std::string& folder, const std::string& stem) {
  const auto us = stem.rfind('_');
  return folder + "/" + ((us == std::string::npos || us == 0) ? stem : stem.substr(0, us));
}

}  // namespace

Result<std::vector<CropRow>> parse_crops_csv(std::string_view text, const std::string& source) {
  std::vector<CropRow> rows;
  std::optional<std::map<std::string, std::size_t>> column;  // header name -> index
  std::size_t n_columns = 0, c_folder = 0, c_stem = 0;
  std::set<std::pair<std::string, std::string>> seen;
  std::size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line = trim(text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos));
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    if (line.empty()) continue;
    const std::string where = "line " + std::to_string(line_no);
    const std::vector<std::string_view> fields = split_fields(line);
    if (!column) {
      column.emplace();
      for (std::size_t i = 0; i < fields.size(); ++i) (*column)[std::string(trim(fields[i]))] = i;
      n_columns = fields.size();
      for (auto [name, index] : {std::pair{"folder", &c_folder}, {"stem", &c_stem}}) {
        const auto it = column->find(name);
        if (it == column->end()) return Error(ErrorKind::kParse, source, where, std::string("the header has no column \"") + name + "\"");
        *index = it->second;
      }
      continue;
    }
    if (fields.size() != n_columns) {
      return Error(ErrorKind::kParse, source, where,
                   "expected " + std::to_string(n_columns) + " fields (as the header), found " + std::to_string(fields.size()));
    }
    CropRow r;
    r.folder = std::string(trim(fields[c_folder]));
    r.stem = std::string(trim(fields[c_stem]));
    if (r.folder.empty()) return Error(ErrorKind::kInvalid, source, where + ": folder", "empty");
    if (r.stem.empty()) return Error(ErrorKind::kInvalid, source, where + ": stem", "empty");
    if (!seen.insert({r.folder, r.stem}).second) {
      return Error(ErrorKind::kInvalid, source, where + ": stem", "the crop " + r.folder + "/" + r.stem + " is listed twice");
    }
    r.source_photo = source_photo_of(r.folder, r.stem);
    rows.push_back(std::move(r));
  }
  if (!column) return Error(ErrorKind::kParse, source, "header", "no header line (an empty file)");
  return rows;
}

Result<std::vector<CropRow>> read_crops_csv(const fs::path& path) {
  auto bytes = schema::read_file(path, kMaxCropsCsvBytes);
  if (!bytes) return bytes.error();
  return parse_crops_csv(*bytes, path.string());
}

namespace {

// The crops.csv files met so far, each read once.
class CropTables {
 public:
  struct Table {
    fs::path path;
    std::map<std::pair<std::string, std::string>, const CropRow*> by_crop;  // (folder, stem)
    std::vector<CropRow> rows;
    std::set<std::string> folders_used;
  };

  // The table of the crops.csv in `dir`, or none; an unreadable or malformed one is an error.
  Result<Table*> at(const fs::path& dir) {
    const fs::path csv = (dir / kCropsCsvName).lexically_normal();
    auto it = tables_.find(csv);
    if (it != tables_.end()) return it->second ? &*it->second : nullptr;
    std::optional<Table>& slot = tables_[csv];
    std::error_code ec;
    if (!fs::is_regular_file(csv, ec)) return static_cast<Table*>(nullptr);
    auto rows = read_crops_csv(csv);
    if (!rows) return rows.error();
    slot.emplace();
    slot->path = csv;
    slot->rows = std::move(rows).value();
    for (const CropRow& r : slot->rows) slot->by_crop[{r.folder, r.stem}] = &r;
    return &*slot;
  }

  std::map<fs::path, std::optional<Table>>& all() { return tables_; }

 private:
  std::map<fs::path, std::optional<Table>> tables_;
};

}  // namespace

Result<FoldPlan> assign_dataset_folds(const std::vector<FoldItem>& items, int k, std::uint64_t seed) {
  CropTables tables;
  FoldPlan plan;
  plan.group.resize(items.size());
  plan.name.resize(items.size());
  std::vector<std::string> universe;  // one entry per crop row of the folders used, one per other item
  for (std::size_t i = 0; i < items.size(); ++i) {
    const FoldItem& it = items[i];
    fs::path looked_up = it.mirror_of;
    if (looked_up.empty()) {
      looked_up = it.image;
      const std::string stem = looked_up.stem().string();
      if (stem.size() > 5 && stem.ends_with("_flip")) looked_up.replace_filename(stem.substr(0, stem.size() - 5) + looked_up.extension().string());
    }
    const fs::path folder = looked_up.parent_path();
    auto table = tables.at(folder.parent_path());
    if (!table) return table.error();
    const CropRow* row = nullptr;
    if (*table) {
      const auto r = (*table)->by_crop.find({folder.filename().string(), looked_up.stem().string()});
      if (r != (*table)->by_crop.end()) row = r->second;
    }
    if (row) {
      plan.group[i] = row->source_photo;
      plan.name[i] = row->folder + "/" + it.image.filename().string();
      (*table)->folders_used.insert(row->folder);
      ++plan.from_crops;
    } else {
      plan.group[i] = it.fallback_group;
      plan.name[i] = it.name;
      universe.push_back(it.fallback_group);
    }
  }
  for (auto& [path, table] : tables.all()) {
    if (!table || table->folders_used.empty()) continue;
    plan.crops_csv.push_back(path);
    for (const CropRow& r : table->rows) {
      if (table->folders_used.count(r.folder)) universe.push_back(r.source_photo);
    }
  }
  auto folds = assign_folds(universe, k, seed);
  if (!folds) return folds.error();
  std::map<std::string, int> fold_of;
  for (std::size_t u = 0; u < universe.size(); ++u) fold_of[universe[u]] = (*folds)[u];
  plan.fold.reserve(items.size());
  std::vector<int> count(static_cast<std::size_t>(k), 0);
  for (const std::string& g : plan.group) {
    plan.fold.push_back(fold_of.at(g));
    ++count[static_cast<std::size_t>(plan.fold.back())];
  }
  for (int f = 0; f < k; ++f) {
    if (count[static_cast<std::size_t>(f)] == 0) {
      return Error(
          ErrorKind::kInvalid, "assign_dataset_folds", "k",
          "fold " + std::to_string(f) + " of " + std::to_string(k) + " holds none of the " + std::to_string(items.size()) +
              " items (the folds are made over every crop their crops.csv lists for their folders): give more of the dataset or fewer folds");
    }
  }
  return plan;
}

}  // namespace avateer::trainer
