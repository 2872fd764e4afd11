// The parsers of a dataset's text files (dataset.hpp), on the file's bytes
// rather than its path, so that tests and the fuzz targets (fuzz/) reach them
// without a dataset folder. `path` only names the file in error messages.
// Each throws FormatError (naming the file and line) for a malformed line
// and DataError for a line that is well-formed but unusable, exactly as
// load_dataset reports them.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "spatialrel/dataset.hpp"

namespace spatialrel::data {

// Looks a name up; -1 when unknown.
using NameIndex = std::function<int(const std::string&)>;

// Lines without their end-of-line characters (LF or CRLF).
std::vector<std::string> split_lines(const std::string& text);

// scenes.txt: a header line, then NAME;t;q2;q1 per scene. Object names are
// resolved with `object_index`; a name twice, an unknown object or a zero
// quaternion is a DataError, and so is a file without scenes.
std::vector<DatasetScene> parse_scenes(const std::string& path, const std::string& text,
                                       const NameIndex& object_index);

// labels.tsv: a header line, then SCENE<TAB>LABEL[<TAB>BASE], BASE one of
// 0, 1, -1 (DatasetScene::base; -1 where the column is absent). Sets the
// label and base of each scene of `scenes` found by `scene_index`; a label for an unknown scene is
// skipped with a warning. Returns the largest label (-1 if none). Does not
// check that every scene got a label.
int parse_labels(const std::string& path, const std::string& text, const NameIndex& scene_index,
                 std::vector<DatasetScene>* scenes, std::vector<std::string>* warnings);

// A split list: one scene name per line. Returns the scene indices; an
// unknown scene, a scene listed twice or an empty list is a DataError.
std::vector<int> parse_split_list(const std::string& path, const std::string& text,
                                  const NameIndex& scene_index);

// One line of views.tsv.
struct ViewEntry {
  int scene = -1;
  Pose world_T_camera;
  int points[2] = {0, 0};
};

// views.tsv: a header line, then SCENE<TAB>tx,ty,tz<TAB>qw,qx,qy,qz<TAB>N0<TAB>N1
// per view. An unknown scene, a scene twice, a zero quaternion or a point
// count below 1 is a DataError; a file without views is one too.
std::vector<ViewEntry> parse_views(const std::string& path, const std::string& text, const NameIndex& scene_index);

}  // namespace spatialrel::data
