// The depth camera's flags (perception.hpp, CameraOptions; dataset.hpp,
// ViewOptions), shared by spatialrel_synth --views and spatialrel_train
// --view-share: --view-resolution, --view-intrinsics, --view-distance,
// --view-elevation, --view-azimuth, --view-noise, --view-colour,
// --view-min-points, --view-draws.
#pragma once

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "spatialrel/dataset.hpp"

namespace spatialrel::cli {

struct CameraFlags {
  std::string resolution, intrinsics, distance, elevation, azimuth;
  std::string noise = "on";
  bool colour = false;
  int min_points = ViewOptions{}.min_points;
  int draws = ViewOptions{}.max_draws;

  // Declares the flags on `app`.
  void add_to(CLI::App& app, bool with_colour) {
    const CameraOptions d;
    std::ostringstream res, in, dist, el, az;
    res << d.width << "x" << d.height;
    in << d.fx << "," << d.fy << "," << d.cx << "," << d.cy;
    dist << d.min_distance << "," << d.max_distance;
    el << d.min_elevation_deg << "," << d.max_elevation_deg;
    az << d.min_azimuth_deg << "," << d.max_azimuth_deg;
    app.add_option("--view-resolution", resolution, "the depth image's size (default " + res.str() + ")")
        ->type_name("WxH");
    app.add_option("--view-intrinsics", intrinsics,
                   "pinhole intrinsics in pixels (default " + in.str() + "; give them with --view-resolution)")
        ->type_name("fx,fy,cx,cy");
    app.add_option("--view-distance", distance,
                   "range of the camera's distance to the scene's centre, m (default " + dist.str() + ")")
        ->type_name("MIN,MAX");
    app.add_option("--view-elevation", elevation,
                   "range of its elevation above the table, degrees (default " + el.str() + ")")
        ->type_name("MIN,MAX");
    app.add_option("--view-azimuth", azimuth,
                   "range of its azimuth about the vertical, degrees (default " + az.str() + ")")
        ->type_name("MIN,MAX");
    app.add_option("--view-noise", noise,
                   "the sensor's noise (axial, edge, grazing dropouts, quantisation; docs/dataset.md) or none")
        ->check(CLI::IsMember({"on", "off"}).description(""))
        ->capture_default_str()
        ->type_name("on|off");
    if (with_colour) app.add_flag("--view-colour", colour, "give the views colours (one per object)");
    app.add_option("--view-min-points", min_points,
                   "points each object must show in a view, else another camera is drawn")
        ->capture_default_str()
        ->type_name("N");
    app.add_option("--view-draws", draws, "cameras drawn per scene at most")->capture_default_str()->type_name("N");
  }

  // The options the flags give; UsageError naming the flag for a bad value.
  ViewOptions options() const {
    ViewOptions v;
    CameraOptions& c = v.camera;
    if (!resolution.empty()) {
      const auto x = resolution.find('x');
      const std::vector<double> w = x == std::string::npos ? std::vector<double>{}
                                                           : numbers("view-resolution", resolution.substr(0, x) + "," +
                                                                                            resolution.substr(x + 1), 2);
      if (w.size() != 2 || w[0] != static_cast<int>(w[0]) || w[1] != static_cast<int>(w[1])) {
        throw UsageError("--view-resolution takes WxH in whole pixels, got '" + resolution + "'");
      }
      c.width = static_cast<int>(w[0]);
      c.height = static_cast<int>(w[1]);
      // The default intrinsics scaled to the image (the same field of view).
      const CameraOptions d;
      c.fx = d.fx * c.width / d.width;
      c.fy = d.fy * c.height / d.height;
      c.cx = 0.5 * (c.width - 1);
      c.cy = 0.5 * (c.height - 1);
    }
    if (!intrinsics.empty()) {
      const std::vector<double> k = numbers("view-intrinsics", intrinsics, 4);
      c.fx = k[0];
      c.fy = k[1];
      c.cx = k[2];
      c.cy = k[3];
    }
    range("view-distance", distance, &c.min_distance, &c.max_distance);
    range("view-elevation", elevation, &c.min_elevation_deg, &c.max_elevation_deg);
    range("view-azimuth", azimuth, &c.min_azimuth_deg, &c.max_azimuth_deg);
    if (noise == "off") c.noise = DepthNoise::None();
    c.colour = colour;
    v.min_points = min_points;
    v.max_draws = draws;
    std::string why;
    if (!v.IsValid(&why)) throw UsageError("the camera flags: " + why);
    return v;
  }

  // "a,b,c" -> `count` numbers.
  static std::vector<double> numbers(const std::string& flag, const std::string& text, std::size_t count) {
    std::vector<double> out;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) {
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      if (item.empty() || *end != '\0') throw UsageError("--" + flag + ": '" + item + "' is not a number");
      out.push_back(v);
    }
    if (out.size() != count) {
      throw UsageError("--" + flag + " takes " + std::to_string(count) + " comma-separated numbers, got '" + text +
                       "'");
    }
    return out;
  }

  static void range(const std::string& flag, const std::string& text, double* lo, double* hi) {
    if (text.empty()) return;
    const std::vector<double> r = numbers(flag, text, 2);
    if (!(r[0] <= r[1])) throw UsageError("--" + flag + ": MIN must not exceed MAX, got '" + text + "'");
    *lo = r[0];
    *hi = r[1];
  }

  // One line for logs and model files: the camera as the flags set it.
  static std::string describe(const ViewOptions& v) {
    const CameraOptions& c = v.camera;
    std::ostringstream s;
    s << c.width << "x" << c.height << " f " << c.fx << "," << c.fy << " c " << c.cx << "," << c.cy << "; distance "
      << c.min_distance << "-" << c.max_distance << " m, elevation " << c.min_elevation_deg << "-"
      << c.max_elevation_deg << " deg, azimuth " << c.min_azimuth_deg << "-" << c.max_azimuth_deg << " deg; noise "
      << (c.noise.axial_a == 0 && c.noise.axial_b == 0 && c.noise.quantisation == 0 ? "off" : "on")
      << "; min points " << v.min_points << ", draws " << v.max_draws;
    return s.str();
  }
};

}  // namespace spatialrel::cli
