// The combinations of the imitation benchmark (imitation_benchmark.hpp):
// references of the dataset's classes with pairs of known, never-seen and
// fresh objects, and references beyond the classes with pairs of the
// folders' objects.
#include <algorithm>
#include <map>
#include <random>
#include <utility>

#include "benchmark/fresh_objects.hpp"
#include "benchmark/test_objects.hpp"
#include "benchmark/views.hpp"
#include "spatialrel/dataset.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/imitation_benchmark.hpp"

namespace spatialrel {

std::string ImitationCombination::name() const { return set + "/" + reference + "/" + test_name; }

int ImitationBenchmarkCases::count(const std::string& set) const {
  return static_cast<int>(std::count_if(combinations.begin(), combinations.end(),
                                        [&](const ImitationCombination& c) { return c.set == set; }));
}

const std::map<std::string, int>& ImitationBenchmarkCases::left_out(const std::string& set) const {
  return set == "known" ? left_out_known : set == "fresh" ? left_out_fresh : left_out_unseen;
}

int ImitationBenchmarkCases::left_out_total(const std::string& set) const {
  int n = 0;
  for (const auto& [why, k] : left_out(set)) n += k;
  return n;
}

namespace {

using benchmark::TestObject;

// What the pair sampling of every set shares: the dataset, one random
// stream over the sets in their order, the per-set limit and the output.
struct Sampler {
  const Dataset& dataset;
  std::mt19937_64 rng;
  int limit = 0;
  std::vector<ImitationCombination>* out;
};

// The ordered pairs of distinct objects, shuffled; for known objects only
// pairs of other objects than the reference's.
std::vector<std::pair<int, int>> shuffled_pairs(Sampler* s, const std::string& set,
                                                const std::vector<TestObject>& objects, const DatasetScene& ds) {
  auto in_reference = [&](const TestObject& o) { return o.name == ds.object_names[0] || o.name == ds.object_names[1]; };
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < static_cast<int>(objects.size()); ++a)
    for (int b = 0; b < static_cast<int>(objects.size()); ++b) {
      if (a == b) continue;
      if (set == "known" && (in_reference(objects[a]) || in_reference(objects[b]))) continue;
      pairs.emplace_back(a, b);
    }
  std::shuffle(pairs.begin(), pairs.end(), s->rng);
  return pairs;
}

// Adds up to `tests_per_reference` pairs of `objects` to each reference
// (dataset scene indices), at most Sampler::limit in all. Only pairs whose
// shapes can show the relation in the reference's roles (role_obstacle: a
// flat top to carry, a cavity to contain, the height to be leaned on, a long
// axis to lean); the others are counted in `excluded` by what stands in the
// way (role_obstacle's reason without its sizes).
void add_set(Sampler* s, const std::string& set, const std::vector<TestObject>& objects,
             const std::vector<int>& references, int tests_per_reference, std::map<std::string, int>* excluded) {
  int added = 0;
  for (int r : references) {
    const DatasetScene& ds = s->dataset.scenes[static_cast<std::size_t>(r)];
    const Scene ref = s->dataset.make_scene(static_cast<std::size_t>(r));
    const RelationSummary rr = judge_relation(ref);
    const Relation label = static_cast<Relation>(ds.label);
    const int base = relation_has_base(label) ? (ds.base >= 0 ? ds.base : rr.base) : -1;
    int taken = 0;
    for (const auto& [a, b] : shuffled_pairs(s, set, objects, ds)) {
      if (taken == tests_per_reference) break;
      const Scene test = benchmark::side_by_side(objects[a], objects[b]);
      const std::string obstacle = role_obstacle(test, label, base);
      if (!obstacle.empty()) {
        const std::string why = obstacle.substr(obstacle.find(": ") + 2);
        ++(*excluded)[why.substr(0, why.find(" ("))];
        continue;
      }
      if (s->limit > 0 && added >= s->limit) return;
      ImitationCombination c;
      c.set = set;
      c.reference = ds.name;
      c.label = ds.label;
      c.base = base;
      c.reference_scene = ref;
      c.test_scene = test;
      c.test_name = objects[a].name + "+" + objects[b].name;
      s->out->push_back(std::move(c));
      ++taken;
      ++added;
    }
  }
}

// The fresh set: up to `tests_per_reference` ordered pairs of the fresh
// objects per reference, drawn at random; a pair is left out only when the
// generator's placer cannot put it into the reference's relation
// (FreshObjects::why_not_placeable), counted by its reason.
void add_fresh(Sampler* s, const benchmark::FreshObjects& fresh, const std::vector<int>& references,
               int tests_per_reference, std::map<std::string, int>* excluded) {
  const std::vector<TestObject>& objects = fresh.objects();
  int added = 0;
  for (int r : references) {
    const DatasetScene& ds = s->dataset.scenes[static_cast<std::size_t>(r)];
    const Scene ref = s->dataset.make_scene(static_cast<std::size_t>(r));
    const Relation label = static_cast<Relation>(ds.label);
    const int base = relation_has_base(label) ? (ds.base >= 0 ? ds.base : judge_relation(ref).base) : -1;
    int taken = 0;
    for (const auto& [a, b] : shuffled_pairs(s, "fresh", objects, ds)) {
      if (taken == tests_per_reference) break;
      if (s->limit > 0 && added >= s->limit) return;
      const std::string why = fresh.why_not_placeable(label, a, b, base, s->rng());
      if (!why.empty()) {
        ++(*excluded)[why];
        continue;
      }
      ImitationCombination c;
      c.set = "fresh";
      c.reference = ds.name;
      c.label = ds.label;
      c.base = base;
      c.reference_scene = ref;
      c.test_scene = benchmark::side_by_side(objects[a], objects[b]);
      c.test_name = objects[a].name + "+" + objects[b].name;
      c.role_obstacle = role_obstacle(c.test_scene, label, base);
      s->out->push_back(std::move(c));
      ++taken;
      ++added;
    }
  }
}

// Relations no class names: references of the bundled objects (box, bowl,
// can), each imitated with `tests` ordered pairs of `objects` (the shape
// families' objects of the object seed) drawn at random - none left out.
void add_beyond(const std::vector<TestObject>& references, const std::vector<TestObject>& objects, int tests,
                std::uint64_t seed, std::vector<ImitationCombination>* out) {
  std::map<std::string, TestObject> by_name;
  for (const TestObject& o : references) by_name.emplace(o.name, o);
  std::mt19937_64 rng(seed);
  const int n = static_cast<int>(objects.size());
  for (const benchmark::BeyondRelation& r : benchmark::beyond_relations()) {
    if (!by_name.count(r.object0) || !by_name.count(r.object1) || n < 2) continue;
    const Scene ref = benchmark::beyond_reference(r, by_name.at(r.object0), by_name.at(r.object1));
    for (int k = 0; k < tests; ++k) {
      const int a = std::uniform_int_distribution<int>(0, n - 1)(rng);
      const int b = (a + std::uniform_int_distribution<int>(1, n - 1)(rng)) % n;
      const TestObject& oa = objects[static_cast<std::size_t>(a)];
      const TestObject& ob = objects[static_cast<std::size_t>(b)];
      ImitationCombination c;
      c.set = "beyond";
      c.reference = r.name();
      c.by_pose = true;
      c.tolerances = r.relation.tolerances();
      c.reference_scene = ref;
      c.test_scene = benchmark::side_by_side(oa, ob);
      c.test_name = oa.name + "+" + ob.name;
      out->push_back(std::move(c));
    }
  }
}

// References: per class the first `per_class` test scenes of the split, all
// of them for the known objects and the first of each class for the
// never-seen ones.
void pick_references(const Dataset& dataset, int split, int per_class, std::vector<int>* known,
                     std::vector<int>* unseen) {
  std::map<int, std::vector<int>> by_label;
  for (int i : dataset.splits[static_cast<std::size_t>(split - 1)].test) {
    auto& v = by_label[dataset.scenes[static_cast<std::size_t>(i)].label];
    if (static_cast<int>(v.size()) < per_class) v.push_back(i);
  }
  for (const auto& [label, v] : by_label) {
    known->insert(known->end(), v.begin(), v.end());
    unseen->push_back(v.front());
  }
}

}  // namespace

ImitationBenchmarkCases make_imitation_benchmark_cases(const ImitationBenchmarkOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError(why);
  DatasetLoadOptions lo;
  lo.num_splits = options.split;
  const Dataset dataset = load_dataset(options.dataset, lo);
  ImitationBenchmarkCases cases;
  cases.label_names = dataset.label_names;
  for (const benchmark::BeyondRelation& r : benchmark::beyond_relations()) cases.beyond_relations.push_back(r.name());
  std::vector<int> known_refs, unseen_refs;
  pick_references(dataset, options.split, options.references_per_class, &known_refs, &unseen_refs);
  Sampler sampler{dataset, std::mt19937_64(options.seed), options.limit, &cases.combinations};
  if (options.known) {
    add_set(&sampler, "known", benchmark::objects_of_dataset(dataset), known_refs, options.known_tests,
            &cases.left_out_known);
  }
  const bool folders = !options.object_folders.empty() && (options.never_seen || options.beyond);
  const std::vector<TestObject> unseen =
      folders ? benchmark::objects_of_folders(options.object_folders, options.fit) : std::vector<TestObject>();
  if (folders && options.never_seen)
    add_set(&sampler, "never-seen", unseen, unseen_refs, options.unseen_tests, &cases.left_out_unseen);
  if (folders && options.beyond && options.beyond_tests > 0) {
    const benchmark::FreshObjects shapes(options.object_seed, options.beyond_objects, options.fresh_attempts);
    add_beyond(unseen, shapes.objects(), options.beyond_tests, options.seed, &cases.combinations);
  }
  if (options.fresh && options.fresh_objects > 0) {
    const benchmark::FreshObjects fresh(options.object_seed, options.fresh_objects, options.fresh_attempts);
    add_fresh(&sampler, fresh, unseen_refs, options.fresh_tests, &cases.left_out_fresh);
  }
  if (!options.only.empty()) {
    std::vector<ImitationCombination> kept;
    for (ImitationCombination& c : cases.combinations)
      if (c.name().find(options.only) != std::string::npos) kept.push_back(std::move(c));
    cases.combinations = std::move(kept);
  }
  if (options.views) {
    // Each combination's cameras from its name (FNV-1a), so that --only and
    // --limit do not change what a combination's cameras see.
    for (ImitationCombination& c : cases.combinations) {
      std::uint64_t h = 1469598103934665603ull;
      for (const char ch : c.name()) h = (h ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
      c.views = benchmark::make_views(options, c, h);
      c.has_views = true;
    }
  }
  return cases;
}

}  // namespace spatialrel
