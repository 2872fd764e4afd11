#include "spatialrel/dataset.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>
#include <tuple>

#include "core/atomic_file.hpp"
#include "data/dataset_files.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/io.hpp"

namespace fs = std::filesystem;

namespace spatialrel {
namespace {

// Text files of a dataset are small; anything beyond this is not one.
constexpr std::size_t kMaxTextBytes = 256u << 20;

std::vector<std::string> read_lines(const std::string& path) {
  return data::split_lines(core::read_file(path, kMaxTextBytes));
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return std::string();
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t at = 0;
  while (true) {
    const std::size_t end = s.find(sep, at);
    parts.push_back(s.substr(at, end == std::string::npos ? std::string::npos : end - at));
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return parts;
}

std::string where(const std::string& path, std::size_t line_index) {
  return path + ":" + std::to_string(line_index + 1);
}

// "a,b,c" -> exactly `count` finite numbers, else FormatError naming the line.
std::vector<double> parse_numbers(const std::string& field, std::size_t count, const std::string& path,
                                  std::size_t line, const char* what) {
  const std::vector<std::string> parts = split(field, ',');
  if (parts.size() != count) {
    throw FormatError(where(path, line), std::string(what) + " needs " + std::to_string(count) +
                                             " comma-separated numbers, got '" + field + "'");
  }
  std::vector<double> v;
  for (const auto& raw : parts) {
    const std::string p = trim(raw);
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(p.c_str(), &end);
    if (p.empty() || end != p.c_str() + p.size() || errno == ERANGE || !std::isfinite(x)) {
      throw FormatError(where(path, line), std::string(what) + " has a bad number '" + p + "'");
    }
    v.push_back(x);
  }
  return v;
}

void require_file(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) throw IoError(p.string(), "missing (not a dataset root?)");
  core::require_regular_file(p.string());
}

}  // namespace

bool DatasetLoadOptions::IsValid(std::string* why) const {
  if (num_splits < 0 || num_splits > 1000) {
    if (why) *why = "num_splits must be in [0, 1000]";
    return false;
  }
  if (max_points_per_object == 0) {
    if (why) *why = "max_points_per_object must be positive";
    return false;
  }
  return true;
}

const char* split_folder(SplitKind kind) {
  return kind == SplitKind::kRandom ? "cross_validation_splits" : "cross_validation_splits_object_disjoint";
}

bool parse_object_file_name(const std::string& file_name, std::string* name, double* spacing) {
  static const std::string kTag = "_uniform_leafzise_";
  static const std::string kExt = ".pcd";
  if (file_name.size() <= kTag.size() + kExt.size()) return false;
  if (file_name.compare(file_name.size() - kExt.size(), kExt.size(), kExt) != 0) return false;
  const std::size_t tag = file_name.rfind(kTag);
  if (tag == std::string::npos || tag == 0) return false;
  const std::string number =
      file_name.substr(tag + kTag.size(), file_name.size() - kExt.size() - tag - kTag.size());
  char* end = nullptr;
  const double s = std::strtod(number.c_str(), &end);
  if (number.empty() || end != number.c_str() + number.size() || !(s > 0) || !std::isfinite(s)) return false;
  if (name) *name = file_name.substr(0, tag);
  if (spacing) *spacing = s;
  return true;
}

int Dataset::object_index(const std::string& name) const {
  const auto it = object_by_name_.find(name);
  return it == object_by_name_.end() ? -1 : it->second;
}

int Dataset::scene_index(const std::string& name) const {
  const auto it = scene_by_name_.find(name);
  return it == scene_by_name_.end() ? -1 : it->second;
}

std::vector<int> Dataset::label_counts() const {
  std::vector<int> counts(label_names.size(), 0);
  for (const auto& s : scenes) {
    if (s.label >= 0 && s.label < static_cast<int>(counts.size())) ++counts[s.label];
  }
  return counts;
}

Scene Dataset::make_scene(std::size_t i) const {
  if (i >= scenes.size()) throw OptionsError("scene index " + std::to_string(i) + " out of range");
  const DatasetScene& s = scenes[i];
  Scene scene;
  for (int j = 0; j < 2; ++j) {
    const ObjectCloud& o = objects.at(s.object_ids[j]);
    if (o.points.cols() == 0) {
      throw DataError(root, "object '" + o.name + "' has no points (clouds not loaded?)");
    }
    scene.objects[j] = o;
    scene.poses[j] = s.poses[j];
  }
  return scene;
}

namespace data {

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(at, end - at);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    at = end + 1;
  }
  return lines;
}

std::vector<DatasetScene> parse_scenes(const std::string& sp, const std::string& text,
                                       const NameIndex& object_index) {
  const std::vector<std::string> scene_lines = split_lines(text);
  if (scene_lines.empty()) throw FormatError(sp, "empty file (a header line is expected)");
  std::vector<DatasetScene> scenes;
  std::set<std::string> names;
  for (std::size_t li = 1; li < scene_lines.size(); ++li) {
    const std::string line = trim(scene_lines[li]);
    if (line.empty()) continue;
    const std::vector<std::string> f = split(line, ';');
    if (f.size() < 3 || f.size() > 4) {
      throw FormatError(where(sp, li), "expected NAME;t;q2;q1 (q1 may be empty), got " +
                                           std::to_string(f.size()) + " fields");
    }
    DatasetScene s;
    s.name = trim(f[0]);
    const std::vector<std::string> parts = split(s.name, '_');
    if (parts.size() < 3 || parts[0].empty() || parts[1].empty()) {
      throw FormatError(where(sp, li), "scene name '" + s.name + "' is not OBJ1_OBJ2_ID");
    }
    if (!names.insert(s.name).second) throw DataError(where(sp, li), "scene '" + s.name + "' appears twice");
    s.object_names = {parts[0], parts[1]};
    for (int j = 0; j < 2; ++j) {
      s.object_ids[j] = object_index(s.object_names[j]);
      if (s.object_ids[j] < 0) {
        throw DataError(where(sp, li), "scene '" + s.name + "' names unknown object '" + s.object_names[j] + "'");
      }
    }
    const auto t = parse_numbers(f[1], 3, sp, li, "translation");
    const auto q2 = parse_numbers(f[2], 4, sp, li, "rotation of object 2");
    s.poses[1].translation = Eigen::Vector3d(t[0], t[1], t[2]);
    s.poses[1].rotation = Eigen::Quaterniond(q2[0], q2[1], q2[2], q2[3]);
    if (f.size() == 4 && !trim(f[3]).empty()) {
      const auto q1 = parse_numbers(f[3], 4, sp, li, "rotation of object 1");
      s.poses[0].rotation = Eigen::Quaterniond(q1[0], q1[1], q1[2], q1[3]);
    }
    for (int j = 0; j < 2; ++j) {
      if (s.poses[j].rotation.norm() < 1e-9) throw DataError(where(sp, li), "zero rotation quaternion");
    }
    scenes.push_back(std::move(s));
  }
  if (scenes.empty()) throw DataError(sp, "no scenes");
  return scenes;
}

int parse_labels(const std::string& lp, const std::string& text, const NameIndex& scene_index,
                 std::vector<DatasetScene>* scenes, std::vector<std::string>* warnings) {
  const std::vector<std::string> label_lines = split_lines(text);
  if (label_lines.empty()) throw FormatError(lp, "empty file (a header line is expected)");
  int max_label = -1;
  for (std::size_t li = 1; li < label_lines.size(); ++li) {
    const std::string line = trim(label_lines[li]);
    if (line.empty()) continue;
    const std::vector<std::string> f = split(line, '\t');
    if (f.size() != 2 && f.size() != 3) throw FormatError(where(lp, li), "expected SCENE<TAB>LABEL[<TAB>BASE]");
    const std::string name = trim(f[0]), value = trim(f[1]);
    char* end = nullptr;
    errno = 0;
    const long label = std::strtol(value.c_str(), &end, 10);
    if (value.empty() || end != value.c_str() + value.size() || errno == ERANGE || label < 0 || label > 10000) {
      throw FormatError(where(lp, li), "label '" + value + "' is not an integer in [0, 10000]");
    }
    int base = -1;
    if (f.size() == 3) {
      const std::string b = trim(f[2]);
      if (b == "0" || b == "1" || b == "-1") base = std::stoi(b);
      else throw FormatError(where(lp, li), "base '" + b + "' is not 0, 1 or -1");
    }
    const int idx = scene_index(name);
    if (idx < 0) {
      warnings->push_back(where(lp, li) + ": label for scene '" + name + "' that scenes.txt does not list");
      continue;
    }
    DatasetScene& scene = scenes->at(static_cast<std::size_t>(idx));
    if (scene.label >= 0) throw DataError(where(lp, li), "second label for scene '" + name + "'");
    scene.label = static_cast<int>(label);
    scene.base = base;
    max_label = std::max(max_label, static_cast<int>(label));
  }
  return max_label;
}

std::vector<int> parse_split_list(const std::string& path, const std::string& text,
                                  const NameIndex& scene_index) {
  const std::vector<std::string> lines = split_lines(text);
  std::vector<int> into;
  std::set<int> seen;
  for (std::size_t li = 0; li < lines.size(); ++li) {
    const std::string name = trim(lines[li]);
    if (name.empty()) continue;
    const int idx = scene_index(name);
    if (idx < 0) throw DataError(where(path, li), "unknown scene '" + name + "'");
    if (!seen.insert(idx).second) throw DataError(where(path, li), "scene '" + name + "' listed twice");
    into.push_back(idx);
  }
  if (into.empty()) throw DataError(path, "empty split (no scene names)");
  return into;
}

std::vector<ViewEntry> parse_views(const std::string& path, const std::string& text, const NameIndex& scene_index) {
  const std::vector<std::string> lines = split_lines(text);
  if (lines.empty()) throw FormatError(path, "empty file (a header line is expected)");
  std::vector<ViewEntry> views;
  std::set<int> seen;
  for (std::size_t li = 1; li < lines.size(); ++li) {
    const std::string line = trim(lines[li]);
    if (line.empty()) continue;
    const std::vector<std::string> f = split(line, '\t');
    if (f.size() != 5) {
      throw FormatError(where(path, li), "expected SCENE<TAB>tx,ty,tz<TAB>qw,qx,qy,qz<TAB>N0<TAB>N1, got " +
                                             std::to_string(f.size()) + " fields");
    }
    ViewEntry v;
    const std::string name = trim(f[0]);
    v.scene = scene_index(name);
    if (v.scene < 0) throw DataError(where(path, li), "view of unknown scene '" + name + "'");
    if (!seen.insert(v.scene).second) throw DataError(where(path, li), "scene '" + name + "' has a second view");
    const auto t = parse_numbers(f[1], 3, path, li, "camera position");
    const auto q = parse_numbers(f[2], 4, path, li, "camera rotation");
    const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
    if (rotation.norm() < 1e-9) throw DataError(where(path, li), "zero camera quaternion");
    v.world_T_camera.translation = Eigen::Vector3d(t[0], t[1], t[2]);
    v.world_T_camera.rotation = rotation;
    for (int k = 0; k < 2; ++k) {
      const std::string value = trim(f[static_cast<std::size_t>(3 + k)]);
      char* end = nullptr;
      errno = 0;
      const long n = std::strtol(value.c_str(), &end, 10);
      if (value.empty() || end != value.c_str() + value.size() || errno == ERANGE || n < 1 || n > 100'000'000) {
        throw DataError(where(path, li), "point count '" + value + "' of object " + std::to_string(k) +
                                             " is not an integer >= 1");
      }
      v.points[k] = static_cast<int>(n);
    }
    views.push_back(v);
  }
  if (views.empty()) throw DataError(path, "no views");
  return views;
}

}  // namespace data

Dataset merge_datasets(std::vector<Dataset> parts) {
  if (parts.empty()) throw OptionsError("merge_datasets: no datasets");
  if (parts.size() == 1) {
    parts[0].splits.clear();
    return std::move(parts[0]);
  }
  Dataset d;
  d.label_names = parts[0].label_names;
  // Objects of all parts sorted by name: (name, part, index in the part).
  std::vector<std::tuple<std::string, std::size_t, std::size_t>> order;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Dataset& p = parts[k];
    if (p.label_names != d.label_names) {
      throw DataError(p.root, "its labels are named otherwise than those of " + parts[0].root);
    }
    for (std::size_t i = 0; i < p.objects.size(); ++i) {
      if (d.object_by_name_.count(p.objects[i].name)) {
        throw DataError(p.root, "object '" + p.objects[i].name + "' is in an earlier dataset too");
      }
      d.object_by_name_[p.objects[i].name] = 0;
      order.emplace_back(p.objects[i].name, k, i);
    }
    d.root += (k == 0 ? "" : " + ") + p.root;
  }
  std::sort(order.begin(), order.end());
  std::vector<std::vector<int>> new_id(parts.size());
  for (std::size_t k = 0; k < parts.size(); ++k) new_id[k].assign(parts[k].objects.size(), -1);
  for (const auto& [name, k, i] : order) {
    const int id = static_cast<int>(d.objects.size());
    d.object_by_name_[name] = id;
    new_id[k][i] = id;
    d.objects.push_back(std::move(parts[k].objects[i]));
    d.object_paths.push_back(parts[k].object_paths[i]);
    d.object_spacings.push_back(parts[k].object_spacings[i]);
  }
  for (std::size_t k = 0; k < parts.size(); ++k) {
    // A scene's name holds its objects' names, so distinct objects make
    // distinct scene names.
    const int view_offset = static_cast<int>(d.views.size());
    for (SceneView& v : parts[k].views) d.views.push_back(std::move(v));
    for (DatasetScene& s : parts[k].scenes) {
      for (int& id : s.object_ids) id = new_id[k][static_cast<std::size_t>(id)];
      if (s.view >= 0) s.view += view_offset;
      d.scene_by_name_[s.name] = static_cast<int>(d.scenes.size());
      d.scenes.push_back(std::move(s));
    }
    for (std::string& w : parts[k].warnings) d.warnings.push_back(std::move(w));
  }
  return d;
}

Dataset load_dataset(const std::string& root, const DatasetLoadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
  Dataset d;
  d.root = root;
  const fs::path base(root);
  std::error_code ec;
  if (!fs::is_directory(base, ec)) throw IoError(root, "dataset root is not a folder");

  // ---- objects: every NAME_uniform_leafzise_<spacing>.pcd below objects/
  const fs::path objects_dir = base / "objects";
  if (!fs::is_directory(objects_dir, ec)) throw IoError(objects_dir.string(), "missing objects folder");
  std::vector<std::pair<std::string, fs::path>> found;
  std::map<std::string, double> spacing_of;
  for (auto it = fs::recursive_directory_iterator(objects_dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    std::string name;
    double spacing = 0;
    if (!parse_object_file_name(it->path().filename().string(), &name, &spacing)) continue;
    if (spacing_of.count(name)) {
      throw DataError(it->path().string(), "a second cloud for object '" + name + "'");
    }
    spacing_of[name] = spacing;
    found.emplace_back(name, it->path());
  }
  if (ec) throw IoError(objects_dir.string(), "cannot list: " + ec.message());
  if (found.empty()) {
    throw DataError(objects_dir.string(), "no object clouds (NAME_uniform_leafzise_<spacing>.pcd)");
  }
  std::sort(found.begin(), found.end());
  for (const auto& [name, path] : found) {
    d.object_by_name_[name] = static_cast<int>(d.objects.size());
    ObjectCloud cloud;
    if (options.load_clouds) {
      ObjectLoadOptions lo;
      lo.max_points = options.max_points_per_object;
      cloud = load_object(path.string(), lo);
      if (cloud.points.cols() == 0) throw DataError(path.string(), "object cloud has no points");
      if (static_cast<std::size_t>(cloud.points.cols()) > options.max_points_per_object) {
        throw DataError(path.string(), "object cloud has more than " +
                                           std::to_string(options.max_points_per_object) + " points");
      }
    }
    cloud.name = name;
    d.objects.push_back(std::move(cloud));
    d.object_paths.push_back(path.string());
    d.object_spacings.push_back(spacing_of[name]);
  }

  // ---- scenes.txt: header, then NAME;t;q2;q1
  const fs::path scenes_path = base / "scenes.txt";
  require_file(scenes_path);
  d.scenes = data::parse_scenes(scenes_path.string(), core::read_file(scenes_path.string(), kMaxTextBytes),
                                [&d](const std::string& name) { return d.object_index(name); });
  for (std::size_t i = 0; i < d.scenes.size(); ++i) d.scene_by_name_[d.scenes[i].name] = static_cast<int>(i);
  const auto scene_index = [&d](const std::string& name) { return d.scene_index(name); };

  // ---- labels.tsv: header, then NAME<TAB>LABEL
  const fs::path labels_path = base / "labels.tsv";
  require_file(labels_path);
  const std::string lp = labels_path.string();
  const int max_label = data::parse_labels(lp, core::read_file(lp, kMaxTextBytes), scene_index,
                                           &d.scenes, &d.warnings);
  for (const auto& s : d.scenes) {
    if (s.label < 0) throw DataError(lp, "no label for scene '" + s.name + "'");
  }

  // ---- label names: label_names.txt if present, else "label i"
  const fs::path names_path = base / "label_names.txt";
  if (fs::exists(names_path, ec)) {
    for (const auto& l : read_lines(names_path.string())) {
      if (!trim(l).empty()) d.label_names.push_back(trim(l));
    }
    if (static_cast<int>(d.label_names.size()) <= max_label) {
      throw FormatError(names_path.string(), "names " + std::to_string(d.label_names.size()) +
                                                 " labels but labels.tsv uses label " + std::to_string(max_label));
    }
  } else {
    for (int l = 0; l <= max_label; ++l) d.label_names.push_back("label " + std::to_string(l));
  }

  // ---- views.tsv and views/: each scene's depth-camera view, if any
  const fs::path views_path = base / "views.tsv";
  if (options.load_views && fs::exists(views_path, ec)) {
    core::require_regular_file(views_path.string());
    const std::vector<data::ViewEntry> entries =
        data::parse_views(views_path.string(), core::read_file(views_path.string(), kMaxTextBytes), scene_index);
    for (const data::ViewEntry& entry : entries) {
      DatasetScene& s = d.scenes[static_cast<std::size_t>(entry.scene)];
      SceneView view;
      view.world_T_camera = entry.world_T_camera;
      for (std::size_t j = 0; j < 2; ++j) view.objects[j].name = s.object_names[j];
      if (options.load_clouds) {
        const fs::path file = base / "views" / view_file_name(s.name);
        require_file(file);
        const Scan scan = read_scan(file.string());
        Scene frame;  // the scene's poses: the view's points go into its objects' frames
        for (std::size_t j = 0; j < 2; ++j) {
          frame.objects[j].name = s.object_names[j];
          frame.poses[j] = s.poses[j];
        }
        view = scan_to_view(scan, frame, file.string());
        view.world_T_camera = entry.world_T_camera;
        for (int j = 0; j < 2; ++j) {
          if (view.objects[static_cast<std::size_t>(j)].size() != entry.points[j]) {
            throw DataError(file.string(), "object " + std::to_string(j) + " has " +
                                               std::to_string(view.objects[static_cast<std::size_t>(j)].size()) +
                                               " points, views.tsv says " + std::to_string(entry.points[j]));
          }
        }
      }
      s.view = static_cast<int>(d.views.size());
      d.views.push_back(std::move(view));
    }
  }

  // ---- splits
  const fs::path split_dir = base / split_folder(options.splits);
  if (options.num_splits > 0 && !fs::is_directory(split_dir, ec)) {
    throw IoError(split_dir.string(), "missing split folder");
  }
  for (int k = 1; k <= options.num_splits; ++k) {
    DatasetSplit split;
    for (const char* part : {"train", "test"}) {
      const fs::path path = split_dir / ("split" + std::to_string(k) + "_" + part + ".txt");
      require_file(path);
      (std::string(part) == "train" ? split.train : split.test) = data::parse_split_list(
          path.string(), core::read_file(path.string(), kMaxTextBytes), scene_index);
    }
    d.splits.push_back(std::move(split));
  }
  return d;
}

}  // namespace spatialrel
