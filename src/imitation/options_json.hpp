// The table behind imitation_options.hpp's settings as JSON, for the
// library's readers and writers (poses.json).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "spatialrel/imitation_options.hpp"

namespace spatialrel::imitation {

struct OptionEntry {
  ImitationOptionInfo info;
  std::function<nlohmann::ordered_json(const ImitationOptions&)> get;
  // Throws OptionsError naming the key for a value of the wrong type.
  std::function<void(ImitationOptions&, const nlohmann::ordered_json&)> set;
};

const std::vector<OptionEntry>& option_entries();

// Every setting, nested by the keys' dots.
nlohmann::ordered_json options_json(const ImitationOptions& options);
// The settings present in `object` applied to `options`; OptionsError names
// `where` and the key.
void apply_options_json(ImitationOptions* options, const nlohmann::ordered_json& object, const std::string& where);

}  // namespace spatialrel::imitation
