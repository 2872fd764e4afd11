#include "imitation/selection.hpp"

#include <limits>
#include <sstream>

namespace spatialrel::imitation {

Selection select_result(const std::vector<SettledCandidate>& settled, const ImitationOptions& options,
                        const std::function<bool(int)>& shows_relation) {
  Selection out;
  if (settled.empty()) return out;
  const bool oracle = options.selection.relation_check;
  auto closest = [&](auto eligible) {
    int best = -1;
    double d = std::numeric_limits<double>::infinity();
    for (int k = 0; k < static_cast<int>(settled.size()); ++k)
      if (eligible(k) && settled[static_cast<std::size_t>(k)].distance < d) {
        d = settled[static_cast<std::size_t>(k)].distance;
        best = k;
      }
    return best;
  };
  int feasible = 0;
  for (const SettledCandidate& s : settled) feasible += s.feasible;
  std::ostringstream log;
  log << feasible << " of " << settled.size() << " settled results feasible; ";
  auto at = [&](int k) -> const SettledCandidate& { return settled[static_cast<std::size_t>(k)]; };
  out.index = closest([&](int k) { return at(k).feasible && at(k).keeps_supports && (!oracle || shows_relation(k)); });
  if (out.index >= 0) {
    log << "kept the closest feasible one" << (oracle ? " the oracle names the reference's relation in" : "");
  } else if (!oracle && feasible > 0) {
    out.index = closest([&](int k) { return at(k).feasible; });
    out.supports_given_up = true;
    log << "none keeps the reference's supports; kept the closest feasible one";
  } else if (oracle && options.selection.fallback_to_feasible && feasible > 0) {
    out.index = closest([&](int k) { return settled[static_cast<std::size_t>(k)].feasible; });
    log << "none shows the reference's relation to the oracle; kept the closest feasible one (the relation given up)";
  } else {
    // Nothing qualifies: the metric's best placement as it was ranked.
    out.index = 0;
    out.settled = false;
    log << (feasible == 0 ? "none feasible" : "no feasible one shows the reference's relation to the oracle")
        << "; kept the best ranked result as it is";
  }
  const SettledCandidate& s = settled[static_cast<std::size_t>(out.index)];
  log << ": '" << s.name << "'" << (out.settled && s.dropped ? " dropped" : "");
  out.log = log.str();
  return out;
}

}  // namespace spatialrel::imitation
