// Pictures of what the pipeline sees: projections as the paper's Fig. 3
// shows them, the image-axis gradient maps of the backward pass and the
// timeline of an imitation (Fig. 7).
// All writers produce PNG through a temporary file and a rename.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialrel/projection.hpp"

namespace spatialrel {

struct FigureOptions {
  // Each projection pixel becomes pixel_scale x pixel_scale screen pixels.
  int pixel_scale = 3;
  // Print "U0 top", "U1 side", "U2 side" above the columns and the row
  // titles on the left.
  bool captions = true;

  bool IsValid(std::string* why) const;
};

// One row of a figure: three views of one scene.
struct FigureRow {
  enum class Kind {
    // Raw projection values (depth + bias, 0 empty) as colour: object 0 in
    // the red channel, object 1 in green, blue empty (paper Fig. 3).
    kProjection,
    // A signed map per view for one object: red positive, blue negative,
    // brightness proportional to |value| / (largest |value| of the row).
    kSignedMap,
  };
  Kind kind = Kind::kProjection;
  std::string title;
  std::vector<float> values;  // 6 x H x H, layout as in projection.hpp
  int object = 0;             // kSignedMap: which object's channels
};

// Writes the rows one under the other, the three views side by side.
// Throws OptionsError for inconsistent rows, IoError when the file cannot be
// written.
void write_figure_png(const std::string& path, int resolution, const std::vector<FigureRow>& rows,
                      const FigureOptions& options = FigureOptions());

// The common case: one scene's projection.
void write_projection_png(const std::string& path, const Projection& projection,
                          const FigureOptions& options = FigureOptions());

// One panel of a timeline: the three views of one scene, stacked top to
// bottom (U0, U1, U2), a title above them and a caption below.
struct TimelinePanel {
  std::string title;    // e.g. "reference", "iteration 12", "result"
  std::string caption;  // e.g. "d = 0.412"
  std::vector<float> values;  // 6 x H x H raw projection values (projection.hpp)
};

// An optimisation run as the paper's Fig. 7 shows it: the panels left to
// right, object 0 in red, object 1 in green, blue empty (as FigureRow's
// kProjection), the view names on the left when options.captions. Titles
// and captions that are too wide for a panel are drawn smaller. Throws
// OptionsError for no panels or a panel of the wrong size, IoError when the
// file cannot be written.
void write_timeline_png(const std::string& path, int resolution,
                        const std::vector<TimelinePanel>& panels,
                        const FigureOptions& options = FigureOptions());

// A scatter plot of embeddings (one column per scene) on their first two
// principal components, coloured by label, with a legend.
void write_embedding_plot_png(const std::string& path, const Eigen::MatrixXf& embeddings,
                              const std::vector<int>& labels,
                              const std::vector<std::string>& label_names,
                              const std::string& title = std::string());

}  // namespace spatialrel
