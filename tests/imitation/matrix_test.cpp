// The imitator end to end over the seven classes (docs/method.md §11): one
// reference scene per class, placed by the generator (ObjectArranger, the
// procedural catalogue) from a fixed seed, each imitated with pairs of other
// catalogue objects standing side by side - the imitation benchmark's test
// arrangement (apps/spatialrel_bench_imitation.cpp) in small. The imitator
// runs with its default options; the relation oracle only judges the
// results (relation_matches: the reference's relation with the reference's
// base), and the number of successes must reach a floor.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "imitation/bundled_scenes.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/synth.hpp"
#include "support/fixtures.hpp"

namespace spatialrel {
namespace {

using testing::bundled_model;

int object_named(const ObjectArranger& catalogue, const std::string& name) {
  for (int i = 0; i < catalogue.num_objects(); ++i)
    if (catalogue.cloud(i).name == name) return i;
  ADD_FAILURE() << "no catalogue object '" << name << "'";
  return -1;
}

// Objects a (object 0) and b (object 1) upright on the table, side by side
// along x and just touching, each frame at its cloud's centroid so that it
// turns about it - the benchmark's test arrangement.
Scene side_by_side(const ObjectCloud& a, const ObjectCloud& b) {
  Scene s;
  s.objects = {a, b};
  std::array<Eigen::Vector3f, 2> lo, hi;
  for (int i = 0; i < 2; ++i) {
    // The cloud with its bounding box's bottom centre at the origin, then
    // its frame moved to the centroid.
    Eigen::Matrix3Xf& p = s.objects[i].points;
    const Eigen::Vector3f box_lo = p.rowwise().minCoeff(), box_hi = p.rowwise().maxCoeff();
    const Eigen::Vector3f bottom_centre((box_lo.x() + box_hi.x()) / 2, (box_lo.y() + box_hi.y()) / 2, box_lo.z());
    lo[i] = box_lo - bottom_centre;
    hi[i] = box_hi - bottom_centre;
    const Eigen::Vector3f c = p.rowwise().mean() - bottom_centre;
    p.colwise() -= bottom_centre + c;
    s.poses[i].translation = c.cast<double>();
  }
  s.poses[1].translation.x() += hi[0].x() - lo[1].x();
  return s;
}

// The reference of each class: the base (object 0) and the other object,
// placed by the generator from `seed`.
struct Reference {
  Relation relation;
  std::string base, other;
  std::uint64_t seed;
};

const std::vector<Reference>& references() {
  static const std::vector<Reference> r = {
      {Relation::kOnTop, "book", "coffeemug", 1},
      {Relation::kOnTopCorner, "shoebox", "sodacan", 1},
      {Relation::kInside, "fruitcrate", "sodacan", 1},
      {Relation::kInsideInclined, "fruitcrate", "winebottle", 1},
      {Relation::kNextTo, "cerealbox", "tallmug", 1},
      {Relation::kInclined, "cerealbox", "winebottle", 1},
      {Relation::kTouching, "milkcarton", "chipscan", 1},
  };
  return r;
}

// The test pairs, in the order they are tried, none of them holding an
// object of a reference; object 0 takes the reference base's role. Deep
// containers with a can or a bottle, tall and low boxes and tins with
// something to carry or lean: each class finds kPairsPerClass of them that
// can show it; once it has, the later pairs are not tried.
const std::vector<std::pair<std::string, std::string>>& test_pairs() {
  static const std::vector<std::pair<std::string, std::string>> p = {
      {"storagebox", "soupcan"}, {"crackerbox", "waterbottle"}, {"cerealbowl", "saucebottle"},
      {"teabox", "coffeetin"},   {"saladbowl", "sugarbox"},     {"coffeetin", "tunacan"},
      {"sugarbox", "tunacan"},
  };
  return p;
}

constexpr int kPairsPerClass = 3;

struct Case {
  Relation relation = Relation::kNone;
  std::string pair;
  Relation result = Relation::kNone;
  int result_base = -1;
  bool success = false;
  double seconds = 0;
};

// Each reference with the first kPairsPerClass test pairs whose shapes can
// show its class in its roles. Which pairs can is decided by the generator:
// it must place the pair in the class (ObjectArranger::arrange - a flat top
// wide enough to carry, a cavity to hold, the height to be leaned on, a long
// axis to lean, and a plausible placement found), a test the imitator does
// not consult.
TEST(ImitationMatrix, ImitatesEveryClassWithOtherCataloguePairs) {
  const ModelFile& model = bundled_model();
  const ObjectArranger catalogue;
  ImitationOptions options;
  options.execution.threads = 2;

  std::vector<Case> cases;
  std::ostringstream left_out;
  for (const Reference& ref : references()) {
    const int base = object_named(catalogue, ref.base), other = object_named(catalogue, ref.other);
    ASSERT_GE(base, 0);
    ASSERT_GE(other, 0);
    Scene reference;
    std::string why;
    ASSERT_TRUE(catalogue.arrange(ref.relation, base, other, ref.seed, &reference, false, 200, &why))
        << relation_name(ref.relation) << ": " << why;
    // The base is object 0; the oracle reads the reference as its class.
    const int reference_base = relation_has_base(ref.relation) ? 0 : -1;
    const RelationSummary judged_reference = judge_relation(reference);
    ASSERT_TRUE(relation_matches(ref.relation, reference_base, judged_reference))
        << relation_name(ref.relation) << ": " << judged_reference.BriefReport();

    int run = 0;
    for (const auto& [a, b] : test_pairs()) {
      if (run == kPairsPerClass) break;
      const int ia = object_named(catalogue, a), ib = object_named(catalogue, b);
      ASSERT_GE(ia, 0);
      ASSERT_GE(ib, 0);
      const std::string pair = a + "+" + b;
      Scene placed;
      std::string reason;
      if (!catalogue.arrange(ref.relation, ia, ib, ref.seed, &placed, false, 200, &reason)) {
        // The generator's reason, with the shapes' in words (role_obstacle,
        // reporting only).
        const Scene test = side_by_side(catalogue.cloud(ia), catalogue.cloud(ib));
        const std::string obstacle = role_obstacle(test, ref.relation, reference_base);
        left_out << "  " << std::left << std::setw(16) << relation_name(ref.relation) << std::setw(24) << pair
                 << reason;
        if (!obstacle.empty()) left_out << " (" << obstacle.substr(obstacle.find(": ") + 2) << ")";
        left_out << "\n";
        continue;
      }
      ++run;
      const Scene test = side_by_side(catalogue.cloud(ia), catalogue.cloud(ib));
      const ImitationSummary s = imitate(model, reference, test, options);
      const RelationSummary judged = judge_relation(s.result);
      Case c;
      c.relation = ref.relation;
      c.pair = pair;
      c.result = judged.relation;
      c.result_base = judged.base;
      c.success = relation_matches(ref.relation, reference_base, judged);
      c.seconds = s.seconds;
      cases.push_back(c);
    }
    EXPECT_EQ(run, kPairsPerClass) << relation_name(ref.relation);
  }

  // The per-class table and every case.
  int successes = 0;
  std::ostringstream table;
  table << std::left << std::setw(16) << "class" << std::right << std::setw(4) << "n" << std::setw(5) << "ok"
        << "\n";
  for (const Reference& ref : references()) {
    int n = 0, ok = 0;
    for (const Case& c : cases)
      if (c.relation == ref.relation) ++n, ok += c.success;
    successes += ok;
    table << std::left << std::setw(16) << relation_name(ref.relation) << std::right << std::setw(4) << n
          << std::setw(5) << ok << "\n";
    ::testing::Test::RecordProperty(relation_name(ref.relation), std::to_string(ok) + "/" + std::to_string(n));
  }
  const int total = static_cast<int>(cases.size());
  table << std::left << std::setw(16) << "all" << std::right << std::setw(4) << total << std::setw(5) << successes
        << "\n";
  ::testing::Test::RecordProperty("successes", std::to_string(successes) + "/" + std::to_string(total));
  std::cout << "imitation matrix (the bundled model, default options, threads 2):\n" << table.str();
  std::cout << "cases:\n";
  for (const Case& c : cases) {
    std::cout << "  " << std::left << std::setw(16) << relation_name(c.relation) << std::setw(24) << c.pair
              << (c.success ? "success" : "failure") << "  result " << relation_name(c.result);
    if (c.result_base >= 0) std::cout << " (base " << c.result_base << ")";
    std::cout << std::fixed << std::setprecision(2) << "  " << c.seconds << " s\n";
  }
  if (!left_out.str().empty())
    std::cout << "pairs left out, their shapes cannot show the class in the reference's roles:\n" << left_out.str();

  // The bundled model imitates 20 of these 21 cases (the one failure: the
  // sugar box leaning inside the salad bowl comes out standing in it). The
  // floor leaves room for two more failures, so that losing a whole class
  // (three cases) or failures spread over several classes fail the test.
  constexpr int kFloor = 18;
  EXPECT_EQ(total, kNumRelations * kPairsPerClass);
  EXPECT_GE(successes, kFloor) << table.str();
}

}  // namespace
}  // namespace spatialrel
