// The imitation result file, poses.json: what spatialrel_imitate writes and
// prints with --json, for robot software that runs imitate() itself and for
// programs that act on a result written elsewhere.
//
// The file is one JSON object; poses are
//     {"translation": [x, y, z], "quaternion_wxyz": [w, x, y, z]}
// in metres, world frame, quaternion in (w, x, y, z) order as in Pose. Each
// object i has its pose before ("initial") and after ("final") the
// imitation and the rigid motion a robot executes ("motion"):
// p_final = R(motion) p_initial + t(motion) for every point p of the object.
// The keys and their order are the tool's (its --help lists them); numbers
// are written with every digit needed to read back the same double.
//
// Reading checks the structure and the values: read_imitation_poses throws
// IoError for a file it cannot read, FormatError naming the file and the key
// for content that is not JSON or not this document (truncated, a key
// missing, a value of the wrong type), and DataError for values it cannot
// use (a quaternion that is not of unit length, a non-finite pose, an
// unknown relation or option name).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "spatialrel/feasibility.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/relation.hpp"
#include "spatialrel/scene.hpp"

namespace spatialrel {

// What a record holds beside the summary: the run's inputs as the caller
// names them.
struct ImitationRun {
  std::string reference_file;
  std::string test_file;
  std::string model_file;
  // The unit the scene files were read in (load_scene).
  LengthUnit units = LengthUnit::kMetre;
  // As passed to imitate() (the callback is not recorded).
  ImitationOptions options;
  // Verdicts the caller already has, so that imitation_record need not
  // judge them again: the relation oracle's on the test scene as given
  // (judge_relation) and, for a summary without a feasibility check, the
  // result's feasibility on the test scene's table.
  std::optional<RelationSummary> test_relation;
  std::optional<FeasibilitySummary> result_feasibility;
};

// The content of poses.json.
struct ImitationRecord {
  struct Object {
    std::string name;
    Pose initial;
    Pose final_pose;
    Pose motion;
  };
  // The relation oracle's verdict (relation.hpp): the relation and its base
  // object (-1 for the symmetric relations).
  struct Verdict {
    Relation relation = Relation::kNone;
    int base = -1;
  };
  // The oracle on the reference, on the test scene as given ("before") and on
  // the result ("after"); `match` is the imitation's success: the result
  // shows the reference's relation with the same base (relation_matches).
  struct Relations {
    Verdict reference;
    Verdict before;
    Verdict after;
    bool match = false;
  };
  // The result's physical feasibility (FeasibilitySummary, on the test
  // scene's table).
  struct Feasibility {
    bool feasible = false;
    bool simulated = false;
    std::vector<std::string> reasons;
  };
  // One result of the settling stage (SettledCandidate without its poses).
  struct Settled {
    std::string name;
    double distance_before = 0;
    double distance = 0;
    bool dropped = false;
    bool feasible = false;
  };
  std::string reference_file;
  std::string test_file;
  std::string model_file;
  Relations relations;
  Feasibility feasibility;
  double initial_distance = 0;
  double final_distance = 0;
  ImitationSummary::Termination termination = ImitationSummary::Termination::kConverged;
  std::string message;
  double seconds = 0;
  int cost_evaluations = 0;
  int gradient_evaluations = 0;
  int placements_ranked = 0;
  int placements_distinct = 0;
  std::vector<FilterReport> filters;
  std::string chosen;
  std::string selection;
  bool oracle_assisted = false;
  std::vector<std::string> notes;
  std::array<Object, 2> objects;
  int best_start = -1;  // index into `starts`; -1: an unrefined candidate won
  std::vector<ImitationStartSummary> starts;
  std::vector<Settled> settled;
  std::vector<double> distances;  // the kept result's way (ImitationSummary::distances)
  // The run's settings, every one of them (imitation_option_table(); the
  // callback aside), and the unit the scene files were read in: with the
  // files above they repeat the run.
  ImitationOptions options;
  LengthUnit units = LengthUnit::kMetre;
};

// The record of an imitation. What neither the summary nor `run` holds is
// judged here: the relation oracle's verdict on the test scene as given (the
// summary's result in its initial poses) and, when the summary has no
// feasibility check (Settling::enabled off),
// assess_feasibility of the result on the test scene's table (its lowest
// point), which may run the rigid-body simulation. Throws
// OptionsError when the summary has no relations
// (Execution::report_relations was off), DataError for a summary
// whose scene is unusable.
ImitationRecord imitation_record(const ImitationSummary& summary, const ImitationRun& run);

// The record as the JSON document of poses.json, indented by two spaces and
// ending in a newline. Non-empty `files` (key, path) are appended as the
// object "files", as spatialrel_imitate --json prints them.
std::string imitation_record_json(
    const ImitationRecord& record,
    const std::vector<std::pair<std::string, std::string>>& files = {});

// imitation_record_json(imitation_record(summary, run)).
std::string imitation_summary_json(const ImitationSummary& summary, const ImitationRun& run);

// Writes the record to `path` through a temporary file renamed into place,
// so a failure never leaves a half-written file. Throws IoError.
void write_imitation_poses(const std::string& path, const ImitationRecord& record);
void write_imitation_poses(const std::string& path, const ImitationSummary& summary,
                           const ImitationRun& run);

// Reads a file written by write_imitation_poses or spatialrel_imitate (a
// "files" object is ignored). Throws IoError, FormatError or DataError
// naming the file (see the top of this header).
ImitationRecord read_imitation_poses(const std::string& path);


// The imitator's settings of a JSON file - a poses.json (its "options") or
// an object of the same form, with any subset of the settings - applied to
// `base`. Throws IoError, FormatError (not JSON, not an object) or DataError
// (an unknown setting or a value of the wrong type) naming the file and the
// key. IsValid still judges the values' ranges.
ImitationOptions read_imitation_options(const std::string& path, ImitationOptions base = {});

}  // namespace spatialrel
