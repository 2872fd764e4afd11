// generate_dataset: objects -> clouds, scenes per class, splits, files.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/feasibility.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"
#include "synth/catalog.hpp"
#include "synth/object_clouds.hpp"
#include "synth/placement.hpp"
#include "synth/rng.hpp"
#include "synth/user_objects.hpp"

namespace fs = std::filesystem;

namespace spatialrel {

bool SynthOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (num_scenes < kNumRelations) {
    return fail("num_scenes must be at least " + std::to_string(kNumRelations) + " (one per class)");
  }
  if (num_scenes > 1'000'000) return fail("num_scenes must be at most 1000000");
  if (num_splits < 1 || num_splits > 1000) return fail("num_splits must be in [1, 1000]");
  if (!(test_share > 0.0 && test_share < 1.0)) return fail("test_share must be in (0, 1)");
  if (!(held_out_object_share > 0.0 && held_out_object_share < 1.0)) {
    return fail("held_out_object_share must be in (0, 1)");
  }
  if (min_object_disjoint_test_scenes < 0) return fail("min_object_disjoint_test_scenes must be >= 0");
  if (!(point_spacing >= 0.0005 && point_spacing <= 0.05)) {
    return fail("point_spacing must be in [0.0005, 0.05] m");
  }
  if (max_points_per_object < 100) return fail("max_points_per_object must be at least 100");
  if (max_attempts_per_scene < 1) return fail("max_attempts_per_scene must be at least 1");
  if (!(group_share >= 0.0 && group_share <= 1.0)) return fail("group_share must be in [0, 1]");
  if (random_objects != 0 && (random_objects < 2 * synth::kNumFamilies || random_objects > 100'000)) {
    return fail("random_objects must be 0 (the fixed catalogue) or in [14, 100000] (two of each family)");
  }
  if (!object_dirs.empty() && random_objects != 0) return fail("object_dirs and random_objects exclude each other");
  if (fresh_objects) {
    if (random_objects != 0) return fail("fresh_objects draws two objects per scene: random_objects must be 0");
    if (!object_dirs.empty()) return fail("fresh_objects and object_dirs exclude each other");
    if (group_share > 0.0) return fail("fresh_objects gives every scene its own objects: group_share must be 0");
  }
  for (const auto& d : object_dirs) {
    if (d.empty()) return fail("object_dirs holds an empty folder name");
  }
  if (!(object_fit >= 0.01 && object_fit <= 2.0)) return fail("object_fit must be in [0.01, 2] m");
  if (!(object_units >= 0.0 && object_units <= 1000.0)) {
    return fail("object_units must be 0 (fit the objects to object_fit) or a length in (0, 1000] m per file unit");
  }
  if (object_units > 0.0 && object_dirs.empty()) return fail("object_units applies to object_dirs only");
  return true;
}

std::string SynthSummary::BriefReport() const {
  std::ostringstream s;
  s << num_scenes << " scenes of " << label_names.size() << " classes (";
  for (std::size_t i = 0; i < scenes_per_label.size(); ++i) {
    s << (i ? ", " : "") << label_names[i] << " " << scenes_per_label[i];
  }
  s << ")";
  if (!impossible_classes.empty()) {
    s << "; impossible with these objects:";
    for (std::size_t i = 0; i < impossible_classes.size(); ++i) s << (i ? ";" : "") << " " << impossible_classes[i];
  }
  if (!feasible_per_label.empty()) {
    int feasible = 0;
    for (int f : feasible_per_label) feasible += f;
    s << ", feasible " << feasible << " (";
    for (std::size_t i = 0; i < feasible_per_label.size(); ++i) {
      s << (i ? ", " : "") << label_names[i] << " " << feasible_per_label[i];
    }
    s << ")";
    if (infeasible_placements > 0) s << " after rejecting " << infeasible_placements << " infeasible placements";
  }
  s << ", " << num_objects << " objects, " << total_points << " points (" << min_points_per_object
    << " to " << max_points_per_object << " per object), " << placement_attempts
    << " placement attempts, " << seconds << " s; object-disjoint test sets hold at least "
    << object_disjoint_min_class_test_scenes << " scenes of every class";
  return s.str();
}

namespace {

using synth::Rng;

std::string format_numbers(const double* v, int n, int decimals) {
  std::string out;
  char buf[64];
  for (int i = 0; i < n; ++i) {
    // Never print "-0.000000": it would differ from "0.000000" for no reason.
    const double scale = std::pow(10.0, decimals);
    double x = std::round(v[i] * scale) / scale;
    if (x == 0.0) x = 0.0;
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, x);
    if (i) out += ',';
    out += buf;
  }
  return out;
}

Eigen::Vector4d wxyz(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  if (q.w() < 0) q.coeffs() *= -1;
  return {q.w(), q.x(), q.y(), q.z()};
}

template <typename T>
void shuffle(std::vector<T>* v, Rng& rng) {
  // Fisher-Yates with our own index draw (std::shuffle is not portable).
  for (int i = static_cast<int>(v->size()) - 1; i > 0; --i) std::swap((*v)[i], (*v)[rng.index(i + 1)]);
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

struct GeneratedScene {
  synth::Placement placement;
  // With fresh objects: the scene's own two objects (placement.base and
  // .other index them) and their clouds.
  std::vector<synth::ObjectModel> objects;
  std::vector<synth::SampledCloud> clouds;
  bool base_is_object1 = true;
  int label = 0;
  int attempts = 0;
  int infeasible = 0;      // placements rejected by assess_feasibility
  int feasible = -1;       // -1 not judged, else 0 / 1
  std::string error;
};

Pose pose_of(const Eigen::Isometry3d& iso) {
  Pose p;
  p.rotation = Pose::FromWxyz(wxyz(iso.linear())).rotation;
  p.translation = iso.translation();
  return p;
}

// ---------------------------------------------------------------- classes

// Why no placement of `relation` succeeded within max_attempts_per_scene
// tries; empty when one did. The tries draw from a stream of the class's
// own, so that the scenes do not depend on this probe.
std::string probe_failure(const synth::SceneSampler& sampler, const SynthOptions& options, Relation relation) {
  Rng rng(synth::mix_seed(options.seed, (5ull << 32) + static_cast<std::uint64_t>(static_cast<int>(relation))));
  synth::Placement probe;
  std::string failure;
  bool ok = false;
  try {
    for (int a = 0; a < options.max_attempts_per_scene && !ok; ++a) {
      ok = sampler.try_sample(relation, rng, &probe, &failure);
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (ok) return "";
  return "no plausible scene in " + std::to_string(options.max_attempts_per_scene) + " attempts (the last: " +
         failure + ")";
}

// The classes the objects can show, over which the scenes are spread: some
// pair has what the class needs (SceneSampler::can_place) and, for the
// user's objects, one placement of it succeeds (probe_failure). The
// catalogues show every class: a class they fail to fill is an error of the
// scene loop, not a class to leave out. Fresh objects are drawn per scene
// until a pair can show its class, so they keep every class. The classes
// left out go to `impossible_classes` as "<class>: <why>".
std::vector<int> showable_classes(const synth::SceneSampler& sampler, const SynthOptions& options,
                                  std::vector<std::string>* impossible_classes) {
  const bool user_objects = !options.object_dirs.empty();
  std::vector<std::string> impossible(kNumRelations);
#pragma omp parallel for schedule(dynamic, 1)
  for (int l = 0; l < kNumRelations; ++l) {
    const auto r = static_cast<Relation>(l);
    impossible[l] = options.fresh_objects ? "" : sampler.why_impossible(r);
    if (!impossible[l].empty() || !user_objects) continue;
    impossible[l] = probe_failure(sampler, options, r);
  }
  std::vector<int> classes;
  for (int l = 0; l < kNumRelations; ++l) {
    if (impossible[l].empty()) {
      classes.push_back(l);
    } else {
      impossible_classes->push_back(std::string(relation_name(static_cast<Relation>(l))) + ": " + impossible[l]);
    }
  }
  return classes;
}

// ----------------------------------------------------------- object clouds

// The object clouds as written to objects/, in catalogue order.
struct ObjectClouds {
  std::vector<ObjectCloud> clouds;
  std::vector<fs::path> files;  // below objects/

  // Appends object m's cloud, sampled at `spacing`: its file
  // <family>/<name>_uniform_leafzise_<spacing>.pcd (the Freiburg dataset's
  // naming, dataset.hpp) and its share of the summary's point counts.
  void add(const synth::ObjectModel& m, ObjectCloud cloud, double spacing, SynthSummary* summary) {
    char file[128];
    std::snprintf(file, sizeof(file), "%s_uniform_leafzise_%.3f.pcd", m.name.c_str(), spacing);
    files.push_back(fs::path(synth::family_name(m.family)) / file);
    const int count = static_cast<int>(cloud.size());
    summary->total_points += count;
    summary->max_points_per_object = std::max(summary->max_points_per_object, count);
    summary->min_points_per_object =
        summary->min_points_per_object < 0 ? count : std::min(summary->min_points_per_object, count);
    clouds.push_back(std::move(cloud));
  }
};

// Writes every cloud to out_dir/objects/, after removing the object clouds
// of an earlier run (perhaps at another spacing, whose names would clash).
void write_object_clouds(const std::string& out_dir, const ObjectClouds& objects) {
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "objects", ec);
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(out_dir) / "objects", ec)) {
    std::string name;
    double spacing = 0;
    if (entry.is_regular_file() && parse_object_file_name(entry.path().filename().string(), &name, &spacing)) {
      fs::remove(entry.path(), ec);
    }
  }
  for (std::size_t k = 0; k < objects.clouds.size(); ++k) {
    const fs::path file = fs::path(out_dir) / "objects" / objects.files[k];
    fs::create_directories(file.parent_path(), ec);
    save_object_cloud(file.string(), objects.clouds[k], PcdEncoding::kAscii);
  }
}

// ------------------------------------------------------------------ scenes

// Whether the scene as written - the two clouds in their placement poses -
// is feasible by the one definition of feasibility.hpp.
bool is_feasible(const ObjectCloud& base, const ObjectCloud& other, const synth::Placement& pl) {
  Scene sc;
  sc.objects = {base, other};
  sc.poses = {pose_of(pl.base_pose), pose_of(pl.other_pose)};
  return assess_feasibility(sc).feasible;
}

// Judges scene g's placement, just made, with the clouds of its base and
// other object. Under kRequire an infeasible placement counts as a failed
// attempt: returns whether the attempt still succeeds.
bool keep_if_feasible(const SynthOptions& options, const ObjectCloud& base, const ObjectCloud& other,
                      GeneratedScene* g) {
  g->feasible = is_feasible(base, other, g->placement) ? 1 : 0;
  if (g->feasible == 0 && options.feasibility == SynthOptions::FeasibilityCheck::kRequire) {
    ++g->infeasible;
    return false;
  }
  return true;
}

// Same-object groups: block `block` of consecutive scenes (one per class
// shown; seven for the catalogues) draws, with probability group_share,
// the pair (of 20 random pairs) that can show the most classes in either
// role; {-1, -1} for an ungrouped block.
std::array<int, 2> group_pair(const synth::SceneSampler& sampler, const SynthOptions& options, int block) {
  if (options.group_share <= 0.0) return {-1, -1};
  Rng rng(synth::mix_seed(options.seed, (4ull << 32) + static_cast<std::uint64_t>(block)));
  if (!rng.chance(options.group_share)) return {-1, -1};
  std::array<int, 2> best{-1, -1};
  int best_classes = 0;
  for (int k = 0; k < 20; ++k) {
    const int a = rng.index(sampler.num_objects()), b = rng.index(sampler.num_objects());
    if (a == b) continue;
    int classes = 0;
    for (int l = 0; l < kNumRelations; ++l) {
      const auto r = static_cast<Relation>(l);
      classes += sampler.can_place(r, a, b) || sampler.can_place(r, b, a) ? 1 : 0;
    }
    if (classes > best_classes) {
      best_classes = classes;
      best = {a, b};
    }
  }
  return best;
}

// Scene g of the catalogue's objects: placement attempts until one is
// plausible (and feasible under kRequire), at most max_attempts_per_scene.
// A same-object group's pair (`group`, {-1, -1} for none) is tried, in the
// roles it can show the class in, for the first half of the attempts; then
// any pair the class allows.
void place_catalog_scene(const synth::SceneSampler& sampler, const std::vector<ObjectCloud>& clouds,
                         const SynthOptions& options, const std::array<int, 2>& group, Rng& rng,
                         GeneratedScene* g) {
  const auto relation = static_cast<Relation>(g->label);
  std::vector<std::array<int, 2>> roles;
  for (const auto& r : {group, std::array<int, 2>{group[1], group[0]}}) {
    if (group[0] >= 0 && sampler.can_place(relation, r[0], r[1])) roles.push_back(r);
  }
  bool ok = false;
  try {
    while (!ok && g->attempts < options.max_attempts_per_scene) {
      ++g->attempts;
      if (!roles.empty() && 2 * g->attempts <= options.max_attempts_per_scene) {
        const auto& r = roles[static_cast<std::size_t>(rng.index(static_cast<int>(roles.size())))];
        ok = sampler.try_place(relation, r[0], r[1], rng, &g->placement);
      } else {
        ok = sampler.try_sample(relation, rng, &g->placement);
      }
      if (ok && options.feasibility != SynthOptions::FeasibilityCheck::kOff) {
        ok = keep_if_feasible(options, clouds[static_cast<std::size_t>(g->placement.base)],
                              clouds[static_cast<std::size_t>(g->placement.other)], g);
      }
    }
  } catch (const std::exception& e) {
    g->error = e.what();
  }
  if (!ok && g->error.empty()) {
    g->error = std::string("no plausible '") + relation_name(relation) + "' scene in " +
               std::to_string(g->attempts) + " attempts" +
               (g->infeasible > 0 ? " (" + std::to_string(g->infeasible) + " plausible ones were infeasible)" : "");
  }
}

// Draw `draw` of fresh scene i: two random objects, their families uniform
// from the stream of (random_object_seed, i, draw) and each one's shape from
// a stream derived from it, so that the objects depend on i and the draw
// alone. They are named rand<family><2i + j>.
std::vector<synth::ObjectModel> draw_fresh_pair(const SynthOptions& options, int i, int draw) {
  const std::uint64_t stream =
      synth::mix_seed(options.random_object_seed, (7ull << 32) + 1000ull * static_cast<std::uint64_t>(i) +
                                                      static_cast<std::uint64_t>(draw));
  Rng pick(stream);
  std::vector<synth::ObjectModel> pair;
  for (int j = 0; j < 2; ++j) {
    const auto family = static_cast<synth::Family>(pick.index(synth::kNumFamilies));
    pair.push_back(synth::build_random_object(synth::mix_seed(stream, static_cast<std::uint64_t>(j) + 1), family,
                                              std::string("rand") + synth::family_name(family) +
                                                  std::to_string(2 * i + j)));
  }
  return pair;
}

// The roles {base, other} - {0, 1}, {1, 0}, both or neither - in which the
// pair has what `relation` needs (can_be_base, can_be_other).
std::vector<std::array<int, 2>> fresh_roles(Relation relation, const std::vector<synth::ObjectModel>& pair) {
  std::vector<std::array<int, 2>> roles;
  for (const auto& r : {std::array<int, 2>{0, 1}, std::array<int, 2>{1, 0}}) {
    if (synth::can_be_base(relation, pair[r[0]]) && synth::can_be_other(relation, pair[r[1]])) roles.push_back(r);
  }
  return roles;
}

// Up to `budget` placement attempts of fresh scene i with `pair` in one of
// `roles`, each counted in g->attempts (which stays within
// max_attempts_per_scene). The pair's clouds are sampled from (seed, i)
// when first needed: to judge feasibility, else once a placement succeeds.
// On success the scene keeps the pair and its clouds.
bool place_fresh_pair(const SynthOptions& options, const synth::PlacementOptions& placement_options, int i,
                      const std::vector<synth::ObjectModel>& pair, const std::vector<std::array<int, 2>>& roles,
                      int budget, Rng& rng, GeneratedScene* g) {
  const auto relation = static_cast<Relation>(g->label);
  const synth::SceneSampler local(pair, placement_options);
  std::vector<synth::SampledCloud> sampled;
  auto sample = [&] {
    for (int k = 0; k < 2 && sampled.size() < 2; ++k) {
      sampled.push_back(synth::sample_object_cloud(local, k, options.point_spacing, options.max_points_per_object,
                                                   synth::mix_seed(options.seed, (6ull << 32) + i)));
    }
  };
  bool ok = false;
  for (int a = 0; a < budget && !ok && g->attempts < options.max_attempts_per_scene; ++a) {
    ++g->attempts;
    const auto& r = roles[static_cast<std::size_t>(rng.index(static_cast<int>(roles.size())))];
    ok = local.try_place(relation, r[0], r[1], rng, &g->placement);
    if (ok && options.feasibility != SynthOptions::FeasibilityCheck::kOff) {
      sample();
      ok = keep_if_feasible(options, sampled[static_cast<std::size_t>(g->placement.base)].cloud,
                            sampled[static_cast<std::size_t>(g->placement.other)].cloud, g);
    }
  }
  if (ok) {
    sample();
    g->objects = pair;
    g->clouds = sampled;
  }
  return ok;
}

// Fresh scene i: pairs of random objects are drawn (draw_fresh_pair) until
// one can show the scene's class in some roles; each such pair gets a
// fiftieth of the scene's placement attempts (a pair may never fit: a tray
// on a can's top) before the next is drawn.
void place_fresh_scene(const SynthOptions& options, const synth::PlacementOptions& placement_options, int i,
                       Rng& rng, GeneratedScene* g) {
  const auto relation = static_cast<Relation>(g->label);
  const int budget = std::max(1, options.max_attempts_per_scene / 50);
  bool ok = false;
  try {
    for (int draw = 0; draw < 1000 && !ok && g->attempts < options.max_attempts_per_scene; ++draw) {
      const std::vector<synth::ObjectModel> pair = draw_fresh_pair(options, i, draw);
      const std::vector<std::array<int, 2>> roles = fresh_roles(relation, pair);
      if (roles.empty()) continue;
      ok = place_fresh_pair(options, placement_options, i, pair, roles, budget, rng, g);
    }
  } catch (const std::exception& e) {
    g->error = e.what();
  }
  if (!ok && g->error.empty()) {
    g->error = std::string("no plausible '") + relation_name(relation) + "' scene of fresh objects in " +
               std::to_string(g->attempts) + " attempts";
  }
}

// The scenes: scene i shows class classes[i % classes.size()] and draws
// from a stream of its own, (seed, i), so that the result does not depend
// on the number of threads. The last draw of the stream decides which of
// the two objects is object 1 of the files.
std::vector<GeneratedScene> place_scenes(const synth::SceneSampler& sampler,
                                         const synth::PlacementOptions& placement_options,
                                         const std::vector<ObjectCloud>& clouds, const std::vector<int>& classes,
                                         const SynthOptions& options) {
  const int n = options.num_scenes;
  const int num_classes = static_cast<int>(classes.size());
  std::vector<GeneratedScene> scenes(n);
#pragma omp parallel for schedule(dynamic, 1)
  for (int i = 0; i < n; ++i) {
    GeneratedScene& g = scenes[i];
    g.label = classes[static_cast<std::size_t>(i % num_classes)];
    Rng rng(synth::mix_seed(options.seed, static_cast<std::uint64_t>(i)));
    if (options.fresh_objects) {
      place_fresh_scene(options, placement_options, i, rng, &g);
    } else {
      place_catalog_scene(sampler, clouds, options, group_pair(sampler, options, i / num_classes), rng, &g);
    }
    g.base_is_object1 = rng.chance(0.5);
  }
  return scenes;
}

// Removes from `classes` every class with a scene that failed (its first
// failure, "<class>: <why> at scene i", joins `impossible`); whether one did.
bool drop_failed_classes(const std::vector<GeneratedScene>& scenes, std::vector<int>* classes,
                         std::vector<std::string>* impossible) {
  std::vector<int> failed;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const GeneratedScene& g = scenes[i];
    if (g.error.empty() || std::find(failed.begin(), failed.end(), g.label) != failed.end()) continue;
    failed.push_back(g.label);
    impossible->push_back(std::string(relation_name(static_cast<Relation>(g.label))) + ": " + g.error +
                          " at scene " + std::to_string(i));
  }
  for (int l : failed) classes->erase(std::remove(classes->begin(), classes->end(), l), classes->end());
  return !failed.empty();
}

// Throws the first scene that failed; else adds the scenes' attempts,
// infeasible placements and feasible scenes per class to the summary.
void tally_scenes(const std::vector<GeneratedScene>& scenes, const SynthOptions& options,
                  const std::string& out_dir, SynthSummary* summary) {
  if (options.feasibility != SynthOptions::FeasibilityCheck::kOff) {
    summary->feasible_per_label.assign(kNumRelations, 0);
  }
  for (const auto& g : scenes) {
    if (!g.error.empty()) throw DataError(out_dir, g.error);
    summary->placement_attempts += g.attempts;
    summary->infeasible_placements += g.infeasible;
    if (g.feasible == 1) ++summary->feasible_per_label[static_cast<std::size_t>(g.label)];
  }
}

// Fresh objects join the catalogue in scene order: scene i's objects become
// objects 2i and 2i + 1, and its placement indexes them there.
void adopt_fresh_objects(std::vector<GeneratedScene>* scenes, std::vector<synth::ObjectModel>* catalog,
                         ObjectClouds* objects, SynthSummary* summary) {
  for (auto& g : *scenes) {
    const int first = static_cast<int>(catalog->size());
    for (int j = 0; j < 2; ++j) {
      catalog->push_back(std::move(g.objects[static_cast<std::size_t>(j)]));
      objects->add(catalog->back(), std::move(g.clouds[static_cast<std::size_t>(j)].cloud),
                   g.clouds[static_cast<std::size_t>(j)].spacing, summary);
    }
    g.placement.base += first;
    g.placement.other += first;
    g.objects.clear();
    g.clouds.clear();
  }
}

// ------------------------------------------------------------ scene tables

// Each scene's name (<object 1>_<object 2>_<i>) and its objects 1 and 2 of
// the files (catalogue indices).
struct SceneNames {
  std::vector<std::string> names;
  std::vector<std::array<int, 2>> objects;
};

// Writes labels.tsv (name, class, base column) and scenes.txt (object 2's
// translation from object 1 and both rotations as wxyz quaternions).
SceneNames write_scene_tables(const std::string& out_dir, const std::vector<synth::ObjectModel>& catalog,
                              const std::vector<GeneratedScene>& scenes) {
  const int n = static_cast<int>(scenes.size());
  SceneNames out;
  out.names.resize(n);
  out.objects.resize(n);
  std::vector<std::string> label_lines = {"scene\tlabel\tbase"},
                           scene_lines = {"scene;translation;rotation_object2;rotation_object1"};
  for (int i = 0; i < n; ++i) {
    const GeneratedScene& g = scenes[i];
    const auto& p = g.placement;
    const int o1 = g.base_is_object1 ? p.base : p.other;
    const int o2 = g.base_is_object1 ? p.other : p.base;
    const Eigen::Isometry3d& pose1 = g.base_is_object1 ? p.base_pose : p.other_pose;
    const Eigen::Isometry3d& pose2 = g.base_is_object1 ? p.other_pose : p.base_pose;
    out.objects[i] = {o1, o2};
    out.names[i] = catalog[o1].name + "_" + catalog[o2].name + "_" + std::to_string(i);
    // The base column: which object of the file (0: object 1) holds,
    // contains or is leaned on by the other; -1 for a symmetric relation.
    const int base = relation_has_base(static_cast<Relation>(g.label)) ? (g.base_is_object1 ? 0 : 1) : -1;
    label_lines.push_back(out.names[i] + "\t" + std::to_string(g.label) + "\t" + std::to_string(base));
    const Eigen::Vector3d t = pose2.translation() - pose1.translation();
    const Eigen::Vector4d q2 = wxyz(pose2.linear()), q1 = wxyz(pose1.linear());
    scene_lines.push_back(out.names[i] + ";" + format_numbers(t.data(), 3, 6) + ";" +
                          format_numbers(q2.data(), 4, 7) + ";" + format_numbers(q1.data(), 4, 7));
  }
  core::write_file_atomically((fs::path(out_dir) / "labels.tsv").string(), join_lines(label_lines));
  core::write_file_atomically((fs::path(out_dir) / "scenes.txt").string(), join_lines(scene_lines));
  return out;
}

// ------------------------------------------------------------------ splits

// What the splits are drawn from and written with.
struct SplitInputs {
  const std::string& out_dir;
  const SynthOptions& options;
  const std::vector<GeneratedScene>& scenes;
  const SceneNames& tables;
  const std::vector<std::vector<int>>& by_label;  // scene indices per class
};

// Writes split k of a kind: <folder>/split<k + 1>_train.txt and _test.txt,
// the scenes' names in scene order.
void write_split(const SplitInputs& in, SplitKind kind, int k, std::vector<int> train, std::vector<int> test) {
  std::sort(train.begin(), train.end());
  std::sort(test.begin(), test.end());
  const fs::path dir = fs::path(in.out_dir) / split_folder(kind);
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::vector<std::string> tr, te;
  for (int i : train) tr.push_back(in.tables.names[i]);
  for (int i : test) te.push_back(in.tables.names[i]);
  const std::string base = "split" + std::to_string(k + 1);
  core::write_file_atomically((dir / (base + "_train.txt")).string(), join_lines(tr));
  core::write_file_atomically((dir / (base + "_test.txt")).string(), join_lines(te));
}

// Split k, stratified by class, from stream `tag`: test_share of every
// class (at least one scene) in test. Returns the smallest class count in
// test.
int stratified_split(const SplitInputs& in, SplitKind kind, std::uint64_t tag, int k) {
  Rng rng(synth::mix_seed(in.options.seed, (tag << 32) + k));
  std::vector<int> train, test;
  int smallest = std::numeric_limits<int>::max();
  for (auto members : in.by_label) {
    shuffle(&members, rng);
    const int num_test = std::max(1, static_cast<int>(std::lround(in.options.test_share * members.size())));
    for (int j = 0; j < static_cast<int>(members.size()); ++j) {
      (j < num_test ? test : train).push_back(members[j]);
    }
    if (!members.empty()) smallest = std::min(smallest, std::min(num_test, static_cast<int>(members.size())));
  }
  write_split(in, kind, k, train, test);
  return smallest;
}

// Fresh objects: every object is in one scene, so every split of the
// scenes is object-disjoint; these splits are drawn as the random ones
// (stratified by class) from streams of their own. Returns the smallest
// class count in their test sets.
int fresh_object_disjoint_splits(const SplitInputs& in) {
  int smallest = in.options.num_splits > 0 ? std::numeric_limits<int>::max() : 0;
  for (int k = 0; k < in.options.num_splits; ++k) {
    smallest = std::min(smallest, stratified_split(in, SplitKind::kObjectDisjoint, 3, k));
  }
  return smallest;
}

// The pools an object-disjoint split holds objects out of: the families
// of a catalogue, or all of the user's objects as one pool (their families
// are guesses, often of one object each, and a family held out whole would
// leave training without it).
struct HeldOutPools {
  std::map<synth::Family, std::vector<int>> pools;
  int num_objects = 0;
  bool user_objects = false;
};

// One draw of held-out objects: held_out_object_share of every pool, at
// least one; of the user's objects at least two (a test scene needs two
// held-out objects) and at most all but two (so does a training scene).
std::vector<bool> draw_held_out(const HeldOutPools& p, double share, Rng& rng) {
  std::vector<bool> held_out(static_cast<std::size_t>(p.num_objects), false);
  for (auto [family, members] : p.pools) {
    shuffle(&members, rng);
    int count = std::max(1, static_cast<int>(std::lround(share * members.size())));
    if (p.user_objects) count = std::clamp(count, 2, p.num_objects - 2);
    for (int j = 0; j < count && j < static_cast<int>(members.size()); ++j) held_out[members[j]] = true;
  }
  return held_out;
}

// The scenes of a held-out draw: test scenes use held-out objects only,
// training scenes none (mixed scenes are in neither); `smallest` is the
// smallest count in test of the classes shown.
struct HeldOutSplit {
  std::vector<int> train, test;
  int smallest = std::numeric_limits<int>::max();
};

HeldOutSplit split_by_held_out(const SplitInputs& in, const std::vector<bool>& held_out,
                               const std::vector<int>& classes) {
  HeldOutSplit s;
  std::vector<int> per_class(kNumRelations, 0);
  for (int i = 0; i < static_cast<int>(in.scenes.size()); ++i) {
    const bool h1 = held_out[in.tables.objects[i][0]], h2 = held_out[in.tables.objects[i][1]];
    if (h1 && h2) {
      s.test.push_back(i);
      ++per_class[static_cast<std::size_t>(in.scenes[i].label)];
    }
    if (!h1 && !h2) s.train.push_back(i);
  }
  for (int l : classes) s.smallest = std::min(s.smallest, per_class[static_cast<std::size_t>(l)]);
  return s;
}

// Object-disjoint split k. Which relations a pair of objects can show
// depends on their families (a bowl holds, a plate does not), so one draw of
// held-out objects may leave a class with one or two test scenes: draws are
// repeated until every class has min_object_disjoint_test_scenes (see
// SynthOptions) and no earlier split (`used`) held out the same objects,
// else the best draw is kept. Returns the smallest class count in its test
// set.
int object_disjoint_split(const SplitInputs& in, const HeldOutPools& pools, const std::vector<int>& classes, int k,
                          std::set<std::vector<bool>>* used) {
  Rng rng(synth::mix_seed(in.options.seed, (3ull << 32) + k));
  HeldOutSplit kept;
  std::vector<bool> chosen;
  int best = -1;  // smallest class count of the kept draw
  constexpr int kMaxDraws = 2000;
  for (int round = 0; round < kMaxDraws; ++round) {
    const std::vector<bool> held_out = draw_held_out(pools, in.options.held_out_object_share, rng);
    // A few objects have few held-out sets (four: six); once the first
    // half of the draws found no new one, the user's objects may repeat one.
    if (used->count(held_out) != 0 && !(pools.user_objects && round >= kMaxDraws / 2)) continue;
    HeldOutSplit draw = split_by_held_out(in, held_out, classes);
    if (draw.train.empty() || draw.test.empty()) continue;
    if (draw.smallest > best) {
      best = draw.smallest;
      kept = std::move(draw);
      chosen = held_out;
    }
    if (best >= in.options.min_object_disjoint_test_scenes) break;
  }
  if (kept.train.empty() || kept.test.empty()) {
    throw DataError(in.out_dir, "cannot form an object-disjoint split with scenes on both sides; "
                                "generate more scenes");
  }
  used->insert(chosen);
  write_split(in, SplitKind::kObjectDisjoint, k, kept.train, kept.test);
  return best;
}

// The object-disjoint splits of a catalogue or of the user's objects
// (fewer than four of those cannot form one: a warning, no splits).
// Returns the smallest class count in their test sets, 0 without splits.
int catalog_object_disjoint_splits(const SplitInputs& in, const std::vector<synth::ObjectModel>& catalog,
                                   const std::vector<int>& classes, std::vector<std::string>* warnings) {
  HeldOutPools pools;
  pools.num_objects = static_cast<int>(catalog.size());
  pools.user_objects = !in.options.object_dirs.empty();
  for (int k = 0; k < pools.num_objects; ++k) {
    pools.pools[pools.user_objects ? synth::Family::kBox : catalog[k].family].push_back(k);
  }
  if (pools.user_objects && pools.num_objects < 4) {
    if (in.options.num_splits > 0) {
      warnings->push_back("no object-disjoint splits: " + std::to_string(pools.num_objects) +
                          " objects cannot form them (a split holds out two and trains on two others)");
    }
    return 0;
  }
  if (in.options.num_splits == 0) return 0;
  std::set<std::vector<bool>> used;  // held-out sets of the earlier splits
  int smallest = std::numeric_limits<int>::max();
  for (int k = 0; k < in.options.num_splits; ++k) {
    smallest = std::min(smallest, object_disjoint_split(in, pools, classes, k, &used));
  }
  return smallest;
}

// ---------------------------------------------------------------- examples

// examples/<class>.pcd: the first scene of every class shown, both clouds
// in their poses with object 1 of the files first.
void write_examples(const SplitInputs& in, const std::vector<ObjectCloud>& clouds,
                    const std::vector<std::string>& label_names) {
  const fs::path dir = fs::path(in.out_dir) / "examples";
  std::error_code ec;
  fs::create_directories(dir, ec);
  for (int l = 0; l < kNumRelations; ++l) {
    if (in.by_label[l].empty()) continue;  // a class the objects cannot show
    const int i = in.by_label[l].front();
    const GeneratedScene& g = in.scenes[i];
    Scene scene;
    for (int j = 0; j < 2; ++j) {
      scene.objects[j] = clouds[in.tables.objects[i][j]];
      const bool base = (j == 0) == g.base_is_object1;
      const Eigen::Isometry3d& pose = base ? g.placement.base_pose : g.placement.other_pose;
      scene.poses[j].translation = pose.translation();
      scene.poses[j].rotation = Pose::FromWxyz(wxyz(pose.linear())).rotation;
    }
    save_scene((dir / (label_names[l] + ".pcd")).string(), scene, PcdEncoding::kBinary);
  }
}

// objects_info.json, for the user's objects: each object's file, scale,
// family and stable rests (the down direction in the file's frame, the
// support, and whether the generator stands it so: "upright", "lying" or
// unused), the classes shown and those left out with the reason.
void write_objects_info(const std::string& out_dir, const SynthOptions& options,
                        const std::vector<synth::ObjectModel>& catalog, const ObjectClouds& objects,
                        const std::vector<int>& classes, const std::vector<std::string>& impossible) {
  using nlohmann::json;
  // Rounded to 1 / per (+ 0.0 turns -0 into 0).
  auto round_to = [](double v, double per) { return std::round(v * per) / per + 0.0; };
  json info;
  info["scale"] = options.object_units > 0 ? json{{"units_m", options.object_units}}
                                          : json{{"fit_m", options.object_fit}};
  json list = json::array();
  for (std::size_t k = 0; k < catalog.size(); ++k) {
    const synth::ObjectModel& m = catalog[k];
    json o;
    o["name"] = m.name;
    o["file"] = m.source_file;
    o["cloud"] = objects.files[k].generic_string();
    o["family"] = synth::family_name(m.family);
    o["metres_per_file_unit"] = m.file_scale;
    o["size_m"] = {round_to(2 * m.half_extent.x(), 1e5), round_to(2 * m.half_extent.y(), 1e5),
                   round_to(2 * m.half_extent.z(), 1e5)};
    json rests = json::array();
    for (std::size_t r = 0; r < m.rests.size(); ++r) {
      const synth::RestingPose& p = m.rests[r];
      bool lying = false;
      for (const Eigen::Matrix3d& l : m.lying) {
        lying = lying || (l * m.rests.front().rotation - p.rotation).norm() < 1e-6;
      }
      rests.push_back({{"down_in_file", {round_to(p.down.x(), 1e4), round_to(p.down.y(), 1e4),
                                          round_to(p.down.z(), 1e4)}},
                       {"support_area_cm2", round_to(p.support_area * 1e4, 1e2)},
                       {"com_height_m", round_to(p.com_height, 1e5)},
                       {"tip_deg", round_to(p.tip_deg, 10)},
                       {"drops", p.drops},
                       {"use", r == 0 ? "upright" : lying ? "lying" : "unused"}});
    }
    o["rests"] = rests;
    list.push_back(o);
  }
  info["objects"] = list;
  json shown = json::array();
  for (int l : classes) shown.push_back(relation_name(static_cast<Relation>(l)));
  info["classes"] = shown;
  json left_out = json::array();
  for (const std::string& c : impossible) {
    const std::size_t colon = c.find(": ");
    left_out.push_back({{"class", c.substr(0, colon)}, {"reason", colon == std::string::npos ? "" : c.substr(colon + 2)}});
  }
  info["classes_left_out"] = left_out;
  core::write_file_atomically((fs::path(out_dir) / "objects_info.json").string(), info.dump(2) + "\n");
}

}  // namespace

SynthSummary generate_dataset(const std::string& out_dir, const SynthOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) throw IoError(out_dir, "cannot create the output folder");

  SynthSummary summary;
  // With fresh objects the catalogue is empty until the scenes have drawn
  // theirs (adopt_fresh_objects).
  const bool fresh = options.fresh_objects;
  std::vector<synth::ObjectModel> catalog;
  if (!fresh) {
    catalog = synth::build_objects(options.random_objects, options.random_object_seed, options.object_dirs,
                                   options.object_fit, &summary.warnings, options.object_units);
    summary.rest_search_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (const synth::ObjectModel& m : catalog) {
      if (m.rests.empty()) continue;
      const synth::RestingPose& up = m.rests.front();
      char line[256];
      std::snprintf(line, sizeof(line), "%s: upright on the file's (%.2f, %.2f, %.2f) of %zu stable rest%s, tips at %.0f deg%s",
                    m.name.c_str(), up.down.x() + 0.0, up.down.y() + 0.0, up.down.z() + 0.0, m.rests.size(),
                    m.rests.size() == 1 ? "" : "s", up.tip_deg,
                    m.lying.empty() ? "" : ("; lies in " + std::to_string(m.lying.size())).c_str());
      summary.object_rests.push_back(line);
    }
  }
  const synth::PlacementOptions placement_options;
  const synth::SceneSampler sampler(catalog, placement_options);

  std::vector<int> classes = showable_classes(sampler, options, &summary.impossible_classes);
  const bool user_objects = !options.object_dirs.empty();
  if (classes.empty()) {
    throw DataError(out_dir, "the objects cannot show any class; " + summary.impossible_classes.front());
  }
  const auto too_few_classes = [&] {
    std::string why = "the objects can show " + std::to_string(classes.size()) +
                      " class(es), a dataset needs at least two; left out:";
    for (const std::string& c : summary.impossible_classes) why += "\n  " + c;
    return DataError(out_dir, why);
  };
  if (user_objects && classes.size() < 2) throw too_few_classes();

  // The object clouds are sampled first (the feasibility check judges the
  // clouds as written) and written once every scene has been placed, so
  // that a class that cannot be filled leaves the folder as it was.
  summary.min_points_per_object = -1;
  ObjectClouds objects;
  for (std::size_t k = 0; k < catalog.size(); ++k) {
    const synth::SampledCloud sampled = synth::sample_object_cloud(
        sampler, static_cast<int>(k), options.point_spacing, options.max_points_per_object, options.seed);
    objects.add(catalog[k], sampled.cloud, sampled.spacing, &summary);
  }
  std::vector<GeneratedScene> scenes = place_scenes(sampler, placement_options, objects.clouds, classes, options);
  // The user's objects: a class one of whose scenes found no plausible
  // placement is left out with that scene's reason, and the scenes are
  // placed again over the remaining classes (every scene's stream depends
  // on its index and class only, so the dataset is the one the remaining
  // classes give when they are the classes from the start).
  while (user_objects && drop_failed_classes(scenes, &classes, &summary.impossible_classes)) {
    if (classes.size() < 2) throw too_few_classes();
    scenes = place_scenes(sampler, placement_options, objects.clouds, classes, options);
  }
  tally_scenes(scenes, options, out_dir, &summary);
  if (fresh) adopt_fresh_objects(&scenes, &catalog, &objects, &summary);
  write_object_clouds(out_dir, objects);

  const SceneNames tables = write_scene_tables(out_dir, catalog, scenes);
  std::vector<std::string> label_names;
  for (int l = 0; l < kNumRelations; ++l) label_names.push_back(relation_name(static_cast<Relation>(l)));
  core::write_file_atomically((fs::path(out_dir) / "label_names.txt").string(), join_lines(label_names));

  std::vector<std::vector<int>> by_label(kNumRelations);
  for (int i = 0; i < options.num_scenes; ++i) by_label[scenes[i].label].push_back(i);
  const SplitInputs splits{out_dir, options, scenes, tables, by_label};
  for (int k = 0; k < options.num_splits; ++k) stratified_split(splits, SplitKind::kRandom, 2, k);
  summary.object_disjoint_min_class_test_scenes =
      fresh ? fresh_object_disjoint_splits(splits)
            : catalog_object_disjoint_splits(splits, catalog, classes, &summary.warnings);
  if (options.write_examples) write_examples(splits, objects.clouds, label_names);
  if (user_objects) write_objects_info(out_dir, options, catalog, objects, classes, summary.impossible_classes);

  summary.num_objects = static_cast<int>(catalog.size());
  summary.num_scenes = options.num_scenes;
  summary.label_names = label_names;
  summary.scenes_per_label.assign(kNumRelations, 0);
  for (const auto& g : scenes) ++summary.scenes_per_label[g.label];
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace spatialrel
