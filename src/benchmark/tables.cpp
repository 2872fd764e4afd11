// The tables of the imitation benchmark (imitation_benchmark.hpp): their
// figures from the outcomes, the tables as text and the CSV.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "spatialrel/imitation_benchmark.hpp"

namespace spatialrel {

namespace {

// The q-quantile, linear between the order statistics; 0 for none.
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

// The row of the combinations of `set` for which `in_row` holds.
template <typename InRow>
ImitationSetTable::Row set_row(const ImitationBenchmarkSummary& s, const std::string& set, const std::string& name,
                               InRow in_row) {
  ImitationSetTable::Row row;
  row.name = name;
  row.cells.resize(s.variants.size());
  std::vector<std::vector<double>> times(s.variants.size());
  for (std::size_t c = 0; c < s.outcomes.size(); ++c) {
    if (s.cases.combinations[c].set != set || !in_row(s.cases.combinations[c])) continue;
    ++row.n;
    for (std::size_t v = 0; v < s.variants.size(); ++v) {
      const ImitationOutcome& o = s.outcomes[c][v];
      row.cells[v].ok += o.success;
      row.cells[v].ok_feasible += o.success && o.feasible;
      row.cells[v].implausible += o.success && !o.plausible;
      times[v].push_back(o.seconds);
    }
  }
  for (std::size_t v = 0; v < s.variants.size(); ++v) {
    row.cells[v].median_seconds = percentile(times[v], 0.5);
    row.cells[v].p90_seconds = percentile(times[v], 0.9);
  }
  return row;
}

ImitationSetTable tabulate_set(const ImitationBenchmarkSummary& s, const std::string& set) {
  ImitationSetTable t;
  t.set = set;
  t.left_out = s.cases.left_out(set);
  for (int label = -1; label < static_cast<int>(s.cases.label_names.size()); ++label) {
    const std::string name = label < 0 ? "all" : s.cases.label_names[static_cast<std::size_t>(label)];
    ImitationSetTable::Row row =
        set_row(s, set, name, [&](const ImitationCombination& c) { return label < 0 || c.label == label; });
    if (row.n > 0) t.rows.push_back(std::move(row));
  }
  t.roles_swapped.assign(s.variants.size(), 0);
  t.role_refused_ok.assign(s.variants.size(), 0);
  for (std::size_t c = 0; c < s.outcomes.size(); ++c) {
    if (s.cases.combinations[c].set != set || s.cases.combinations[c].role_obstacle.empty()) continue;
    ++t.role_refused;
    for (std::size_t v = 0; v < s.variants.size(); ++v) t.role_refused_ok[v] += s.outcomes[c][v].success;
  }
  t.reasons.resize(s.variants.size());
  for (std::size_t c = 0; c < s.outcomes.size(); ++c) {
    if (s.cases.combinations[c].set != set) continue;
    for (std::size_t v = 0; v < s.variants.size(); ++v) {
      const ImitationOutcome& o = s.outcomes[c][v];
      t.roles_swapped[v] += o.roles_swapped;
      if (!o.success) continue;
      ImitationSetTable::Reasons& r = t.reasons[v];
      ++r.ok;
      r.infeasible += !o.feasible;
      r.interpenetrating += o.interpenetrating;
      r.floating += o.floating;
      r.unstable += o.unstable;
      r.moved += o.moved;
      r.no_shape += o.no_shape;
    }
  }
  t.through_table.assign(s.variants.size(), 0);
  t.through_other.assign(s.variants.size(), 0);
  t.worst_below_table.assign(s.variants.size(), 0.0);
  t.worst_penetration.assign(s.variants.size(), 0.0);
  t.completion.assign(3, {});
  for (std::size_t c = 0; c < s.outcomes.size(); ++c) {
    const ImitationCombination& k = s.cases.combinations[c];
    if (k.set != set) continue;
    for (std::size_t v = 0; v < s.variants.size(); ++v) {
      const ImitationOutcome& o = s.outcomes[c][v];
      t.through_table[v] += o.through_table;
      t.through_other[v] += o.through_other;
      t.worst_below_table[v] = std::max(t.worst_below_table[v], o.below_table);
      t.worst_penetration[v] = std::max(t.worst_penetration[v], o.penetration);
    }
    if (!k.has_views) continue;
    for (std::size_t m = 0; m < 3; ++m) {
      for (std::size_t i = 0; i < 2; ++i) {
        const CompletionError& e = k.views.errors[i][m];
        ImitationSetTable::Completion& row = t.completion[m];
        ++row.objects;
        row.short_of_bottom += e.bottom_gap > s.through_tolerance;
        row.revolved += m == 2 && k.views.revolved[i];
        row.mean_bottom_gap += std::fabs(e.bottom_gap);
        row.true_to_completed += e.true_to_completed;
        row.completed_to_true += e.completed_to_true;
      }
    }
  }
  for (ImitationSetTable::Completion& row : t.completion) {
    if (row.objects == 0) continue;
    row.mean_bottom_gap /= row.objects;
    row.true_to_completed /= row.objects;
    row.completed_to_true /= row.objects;
  }
  return t;
}

ImitationBeyondTable tabulate_beyond(const ImitationBenchmarkSummary& s) {
  ImitationBeyondTable t;
  std::vector<std::string> names = {"all"};
  names.insert(names.end(), s.cases.beyond_relations.begin(), s.cases.beyond_relations.end());
  for (const std::string& name : names) {
    ImitationBeyondTable::Row row;
    row.name = name;
    row.cells.resize(s.variants.size());
    std::vector<std::vector<double>> times(s.variants.size());
    for (std::size_t c = 0; c < s.outcomes.size(); ++c) {
      const ImitationCombination& combination = s.cases.combinations[c];
      if (combination.set != "beyond" || (name != "all" && combination.reference != name)) continue;
      ++row.n;
      for (std::size_t v = 0; v < s.variants.size(); ++v) {
        row.cells[v].ok += s.outcomes[c][v].success;
        row.cells[v].by_frames += s.outcomes[c][v].by_frames;
        times[v].push_back(s.outcomes[c][v].seconds);
      }
    }
    for (std::size_t v = 0; v < s.variants.size(); ++v) row.cells[v].median_seconds = percentile(times[v], 0.5);
    if (row.n > 0) t.rows.push_back(std::move(row));
  }
  return t;
}

// "k (p%)".
std::string share(int k, int n) {
  std::ostringstream cell;
  cell << k << " (" << std::fixed << std::setprecision(0) << 100.0 * k / n << "%)";
  return cell.str();
}

// Per variant: successes, successes that are also feasible (by
// assess_feasibility), successes the oracle's plausibility report rejects,
// and the median and 90th percentile of the time.
void print_classes(std::ostream& out, const ImitationSetTable& t, const std::vector<std::string>& variants) {
  out << std::left << std::setw(18) << "class" << std::right << std::setw(6) << "n";
  for (const auto& v : variants)
    out << "  | " << std::setw(16) << v << std::setw(11) << "ok+feas" << std::setw(12) << "implausible"
        << std::setw(7) << "med s" << std::setw(7) << "p90 s";
  out << "\n";
  for (const ImitationSetTable::Row& row : t.rows) {
    out << std::left << std::setw(18) << row.name << std::right << std::setw(6) << row.n;
    for (const ImitationSetTable::Cell& cell : row.cells) {
      const std::string bad = std::to_string(cell.implausible) + " of " + std::to_string(cell.ok);
      out << "  | " << std::setw(16) << share(cell.ok, row.n) << std::setw(11) << share(cell.ok_feasible, row.n)
          << std::setw(12) << bad << std::setw(7) << std::setprecision(2) << cell.median_seconds << std::setw(7)
          << cell.p90_seconds << std::setprecision(1);
    }
    out << "\n";
  }
}

void print_set(std::ostream& out, const ImitationSetTable& t, const std::vector<std::string>& variants) {
  out << "\n" << t.set << " objects\n";
  if (!t.left_out.empty()) {
    out << (t.set == "fresh" ? "pairs left out, the generator's placer could not put them into the relation:"
                             : "pairs left out, their shapes cannot show the relation in the reference's roles:");
    const char* sep = " ";
    for (const auto& [why, n] : t.left_out) out << sep << why << " " << n, sep = "; ";
    out << "\n";
  }
  print_classes(out, t, variants);
  // The relation right but the roles swapped (counted as failures).
  out << "\n" << t.set << " objects, the reference's relation with the other object as the base:";
  for (std::size_t v = 0; v < variants.size(); ++v) out << (v ? ", " : " ") << variants[v] << " " << t.roles_swapped[v];
  out << "\n";
  if (t.set == "fresh") {
    out << "fresh objects, pairs the imitator's role rules would refuse (asked and counted): " << t.role_refused
        << ", of them right:";
    for (std::size_t v = 0; v < variants.size(); ++v)
      out << (v ? ", " : " ") << variants[v] << " " << t.role_refused_ok[v];
    out << "\n";
  }
  // Why successful imitations are infeasible (a result may have several
  // reasons); "no shape": an object without a collision shape, checked
  // statically only (not a reason by itself).
  out << "\n" << t.set << " objects, successful imitations: reasons of infeasibility\n";
  out << std::left << std::setw(18) << "variant" << std::right << std::setw(6) << "ok" << std::setw(12) << "infeasible"
      << std::setw(10) << "penetr." << std::setw(10) << "floating" << std::setw(10) << "unstable" << std::setw(10)
      << "moved" << std::setw(10) << "no shape" << "\n";
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const ImitationSetTable::Reasons& r = t.reasons[v];
    out << std::left << std::setw(18) << variants[v] << std::right << std::setw(6) << r.ok << std::setw(12)
        << r.infeasible << std::setw(10) << r.interpenetrating << std::setw(10) << r.floating << std::setw(10)
        << r.unstable << std::setw(10) << r.moved << std::setw(10) << r.no_shape << "\n";
  }
}

// Per variant: results whose objects went through the table or through
// each other, and the worst of each; with views, how the completion methods
// reconstruct the test scenes' objects.
void print_through(std::ostream& out, const ImitationSetTable& t, const std::vector<std::string>& variants,
                   bool views, double tolerance) {
  const double mm = 1000.0;
  out << "\n" << t.set << " objects, every result (complete objects in the poses returned): through the table "
      << "(lowest point more than " << tolerance * mm << " mm below it) or through the other object (penetration "
      << "more than " << tolerance * mm << " mm)\n";
  out << std::left << std::setw(30) << "variant" << std::right << std::setw(8) << "n" << std::setw(10) << "table"
      << std::setw(13) << "worst mm" << std::setw(10) << "other" << std::setw(13) << "worst mm" << "\n";
  const int n = t.rows.empty() ? 0 : t.rows.front().n;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    out << std::left << std::setw(30) << variants[v] << std::right << std::setw(8) << n << std::setw(10)
        << t.through_table[v] << std::setw(13) << t.worst_below_table[v] * mm << std::setw(10) << t.through_other[v]
        << std::setw(13) << t.worst_penetration[v] * mm << "\n";
  }
  if (!views || t.completion.empty() || t.completion[0].objects == 0) return;
  out << "\n" << t.set << " objects, the test scenes' objects completed from their view, against the complete "
      << "object: mean |bottom gap|, objects whose completion ends more than " << tolerance * mm
      << " mm above the true bottom, mean distance true -> completed and completed -> true\n";
  out << std::left << std::setw(12) << "completion" << std::right << std::setw(9) << "objects" << std::setw(14)
      << "|gap| mm" << std::setw(12) << "short" << std::setw(14) << "true->c mm" << std::setw(14) << "c->true mm"
      << std::setw(10) << "revolved" << "\n";
  const char* names[3] = {"none", "columns", "revolve"};
  for (std::size_t m = 0; m < 3; ++m) {
    const ImitationSetTable::Completion& c = t.completion[m];
    out << std::left << std::setw(12) << names[m] << std::right << std::setw(9) << c.objects << std::setw(14)
        << c.mean_bottom_gap * mm << std::setw(12) << c.short_of_bottom << std::setw(14) << c.true_to_completed * mm
        << std::setw(14) << c.completed_to_true * mm << std::setw(10) << c.revolved << "\n";
  }
}

// Relations no class names, per relation: matched within the pose
// tolerances (relative yaw 15 deg where it matters, up vectors 20 deg,
// direction 20 deg, gap 2 cm).
void print_beyond(std::ostream& out, const ImitationBeyondTable& t, const std::vector<std::string>& variants) {
  out << "\nrelations no class names (judged by the relative pose, not by the oracle; 'frames': "
         "by the objects' frames alone, an object's symmetries not counted)\n";
  out << std::left << std::setw(20) << "relation" << std::right << std::setw(6) << "n";
  for (const auto& v : variants) out << "  | " << std::setw(16) << v << std::setw(8) << "frames" << std::setw(7) << "med s";
  out << "\n";
  for (const ImitationBeyondTable::Row& row : t.rows) {
    out << std::left << std::setw(20) << row.name << std::right << std::setw(6) << row.n;
    for (const ImitationBeyondTable::Cell& cell : row.cells)
      out << "  | " << std::setw(16) << share(cell.ok, row.n) << std::setw(8) << cell.by_frames << std::setw(7)
          << std::setprecision(2) << cell.median_seconds << std::setprecision(1);
    out << "\n";
  }
}

}  // namespace

void tabulate_imitation_benchmark(ImitationBenchmarkSummary* summary) {
  summary->sets.clear();
  for (const std::string set : {"known", "never-seen", "fresh"})
    if (summary->cases.count(set) > 0) summary->sets.push_back(tabulate_set(*summary, set));
  summary->beyond = tabulate_beyond(*summary);
}

std::string ImitationBenchmarkSummary::Tables() const {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1);
  for (const ImitationSetTable& t : sets) {
    print_set(out, t, variants);
    print_through(out, t, variants, views, through_tolerance);
  }
  if (!beyond.rows.empty()) print_beyond(out, beyond, variants);
  return out.str();
}

std::string ImitationBenchmarkSummary::Csv() const {
  std::ostringstream f;
  f << "set,reference,label,base,test,solver,relation,success,roles_swapped,plausible,feasible,reasons,seconds,"
       "initial_distance,final_distance,evaluations,settled,ranking_seconds,settling_seconds,below_table,penetration,"
       "through_table,through_other\n";
  for (std::size_t c = 0; c < outcomes.size(); ++c) {
    const ImitationCombination& k = cases.combinations[c];
    for (const ImitationOutcome& o : outcomes[c])
      f << k.set << "," << k.reference << "," << k.label << "," << k.base << "," << k.test_name << "," << o.variant
        << "," << relation_name(o.relation) << "," << o.success << "," << o.roles_swapped << "," << o.plausible << ","
        << o.feasible << ",\"" << (o.pose_match.empty() ? o.reasons : o.pose_match) << "\"," << o.seconds << ","
        << o.initial_distance << "," << o.final_distance << "," << o.evaluations << "," << o.settled << ","
        << o.ranking_seconds << "," << o.settling_seconds << "," << o.below_table << "," << o.penetration << ","
        << o.through_table << "," << o.through_other << "\n";
  }
  return f.str();
}

}  // namespace spatialrel
