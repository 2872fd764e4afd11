#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.hpp"
#include "spatialrel/error.hpp"
#include "spatialrel/visualize.hpp"

namespace spatialrel {
namespace {

constexpr const char* kViewNames[3] = {"U0 top", "U1 side", "U2 side"};

cv::Mat render_view(FigureRow::Kind kind, const std::vector<float>& values, int object,
                    int resolution, int view, float row_max) {
  const int H = resolution;
  const std::size_t plane = static_cast<std::size_t>(H) * H;
  cv::Mat img(H, H, CV_8UC3, cv::Scalar(0, 0, 0));  // BGR
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < H; ++c) {
      const std::size_t k = static_cast<std::size_t>(r) * H + c;
      cv::Vec3b& px = img.at<cv::Vec3b>(r, c);
      if (kind == FigureRow::Kind::kProjection) {
        const float o0 = values[(2 * view) * plane + k];
        const float o1 = values[(2 * view + 1) * plane + k];
        px[2] = static_cast<unsigned char>(std::clamp(o0, 0.0f, 255.0f));  // red
        px[1] = static_cast<unsigned char>(std::clamp(o1, 0.0f, 255.0f));  // green
      } else {
        const float v = values[(2 * view + object) * plane + k];
        const float t = row_max > 0 ? std::min(1.0f, std::abs(v) / row_max) : 0.0f;
        // sqrt keeps small but non-zero gradients visible.
        const auto level = static_cast<unsigned char>(std::lround(255.0f * std::sqrt(t)));
        if (v > 0) px[2] = level;
        if (v < 0) px[0] = level;
      }
    }
  }
  return img;
}

// One view scaled up to a tile, nearest neighbour so pixels stay visible.
void draw_tile(cv::Mat& canvas, const cv::Mat& view, int x, int y, int tile) {
  cv::Mat big;
  cv::resize(view, big, {tile, tile}, 0, 0, cv::INTER_NEAREST);
  big.copyTo(canvas(cv::Rect(x, y, tile, tile)));
}

// Draws `text` with its left end at x and baseline at y, shrunk until it
// fits in `width` pixels (panel titles must not run into the next panel).
void put_fitted_text(cv::Mat& canvas, const std::string& text, int x, int y, int width) {
  constexpr auto kFont = cv::FONT_HERSHEY_SIMPLEX;
  double size = 0.45;
  int baseline = 0;
  while (size > 0.25 && cv::getTextSize(text, kFont, size, 1, &baseline).width > width) size -= 0.05;
  cv::putText(canvas, text, {x, y}, kFont, size, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
}

void write_png(const std::string& path, const cv::Mat& canvas) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", canvas, png)) throw IoError(path, "PNG encoding failed");
  core::write_file_atomically(path, std::string(png.begin(), png.end()));
}

void check_values(const std::string& what, const std::vector<float>& values, int resolution) {
  const std::size_t expected = 6 * static_cast<std::size_t>(resolution) * resolution;
  if (values.size() != expected) {
    throw OptionsError(what + " has " + std::to_string(values.size()) + " values, expected 6 x " +
                       std::to_string(resolution) + "^2");
  }
}

}  // namespace

bool FigureOptions::IsValid(std::string* why) const {
  if (pixel_scale < 1 || pixel_scale > 16) {
    if (why) *why = "pixel_scale must be in [1, 16]";
    return false;
  }
  return true;
}

void write_figure_png(const std::string& path, int resolution, const std::vector<FigureRow>& rows,
                      const FigureOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError("figure options: " + why);
  if (rows.empty()) throw OptionsError("a figure needs at least one row");
  if (resolution < 1) throw OptionsError("figure resolution must be >= 1");
  const std::size_t expected = 6 * static_cast<std::size_t>(resolution) * resolution;
  for (const FigureRow& row : rows) {
    check_values("figure row '" + row.title + "'", row.values, resolution);
    if (row.object != 0 && row.object != 1) throw OptionsError("figure row object must be 0 or 1");
  }
  const int tile = resolution * options.pixel_scale;
  const int gap = 4;
  const int header = options.captions ? 22 : 0;
  const int left = options.captions ? 150 : 0;
  const int width = left + 3 * tile + 2 * gap;
  const int height = header + static_cast<int>(rows.size()) * (tile + gap) - gap;
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(40, 40, 40));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  if (options.captions) {
    for (int v = 0; v < 3; ++v) {
      cv::putText(canvas, kViewNames[v], {left + v * (tile + gap) + 4, 16}, font, 0.5,
                  cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
    }
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const FigureRow& row = rows[r];
    float row_max = 0.0f;
    if (row.kind == FigureRow::Kind::kSignedMap) {
      const std::size_t plane = expected / 6;
      for (int v = 0; v < 3; ++v)
        for (std::size_t k = 0; k < plane; ++k)
          row_max = std::max(row_max, std::abs(row.values[(2 * v + row.object) * plane + k]));
    }
    const int y0 = header + static_cast<int>(r) * (tile + gap);
    for (int v = 0; v < 3; ++v) {
      draw_tile(canvas, render_view(row.kind, row.values, row.object, resolution, v, row_max),
                left + v * (tile + gap), y0, tile);
    }
    if (options.captions && !row.title.empty()) {
      // Titles may be long: break them at spaces to fit the left margin.
      std::vector<std::string> lines(1);
      for (char ch : row.title) {
        if (ch == ' ' && lines.back().size() > 10) {
          lines.emplace_back();
        } else {
          lines.back() += ch;
        }
      }
      for (std::size_t l = 0; l < lines.size(); ++l) {
        cv::putText(canvas, lines[l], {6, y0 + 18 + 18 * static_cast<int>(l)}, font, 0.45,
                    cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
      }
    }
  }
  write_png(path, canvas);
}

void write_projection_png(const std::string& path, const Projection& projection,
                          const FigureOptions& options) {
  FigureRow row;
  row.kind = FigureRow::Kind::kProjection;
  row.values = projection.images();
  write_figure_png(path, projection.resolution(), {row}, options);
}

void write_timeline_png(const std::string& path, int resolution,
                        const std::vector<TimelinePanel>& panels, const FigureOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw OptionsError("figure options: " + why);
  if (resolution < 1) throw OptionsError("timeline resolution must be >= 1");
  if (panels.empty()) throw OptionsError("a timeline needs at least one panel");
  for (std::size_t p = 0; p < panels.size(); ++p) {
    check_values("timeline panel " + std::to_string(p) + " ('" + panels[p].title + "')",
                 panels[p].values, resolution);
  }
  // Panels are columns (time runs left to right as in Fig. 7), the three
  // views rows, so the eye compares one view across the run.
  const int tile = resolution * options.pixel_scale;
  const int gap = 4, panel_gap = 10;
  const int header = options.captions ? 24 : 0;
  const int footer = options.captions ? 24 : 0;
  const int left = options.captions ? 70 : 0;
  const int n = static_cast<int>(panels.size());
  const int width = left + n * tile + (n - 1) * panel_gap;
  const int height = header + 3 * tile + 2 * gap + footer;
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(40, 40, 40));
  if (options.captions) {
    for (int v = 0; v < 3; ++v) {
      put_fitted_text(canvas, kViewNames[v], 6, header + v * (tile + gap) + 18, left - 8);
    }
  }
  for (int p = 0; p < n; ++p) {
    const TimelinePanel& panel = panels[static_cast<std::size_t>(p)];
    const int x0 = left + p * (tile + panel_gap);
    for (int v = 0; v < 3; ++v) {
      draw_tile(canvas, render_view(FigureRow::Kind::kProjection, panel.values, 0, resolution, v, 0),
                x0, header + v * (tile + gap), tile);
    }
    if (options.captions) {
      put_fitted_text(canvas, panel.title, x0 + 2, 17, tile - 4);
      put_fitted_text(canvas, panel.caption, x0 + 2, height - 7, tile - 4);
    }
  }
  write_png(path, canvas);
}

}  // namespace spatialrel
