// spatialrel_project: writes the three orthogonal depth projections of a
// scene file as a PNG (paper Fig. 3), and with --gradient the image-axis
// gradient maps of the loss L = 1/2 sum (U - U_target)^2 to a target scene.
#include <iostream>
#include <string>

#include "cli.hpp"
#include "spatialrel/io.hpp"
#include "spatialrel/projection.hpp"
#include "spatialrel/visualize.hpp"

namespace {

const char* const kDescription = R"(Projects a scene file (PCD with x y z label) to the three orthogonal depth
images the network sees and writes them side by side: object 0 in red,
object 1 in green, blue empty, brighter = nearer the viewer's far side
(value = depth in pixels + 100).)";

struct Flags {
  std::string scene;
  std::string output;
  std::string target;  // --gradient
  std::string kernel = "5";
  std::string units = "m";
  spatialrel::ProjectionOptions po;
  spatialrel::FigureOptions fo;
};

int project(Flags& flags) {
  using namespace spatialrel;
  ProjectionOptions& po = flags.po;
  const FigureOptions& fo = flags.fo;
  const std::string& output = flags.output;
  if (flags.kernel == "sobel") {
    po.gradient_kernel = GradientKernel::kSobel;
    po.gradient_kernel_size = 3;
  } else {
    try {
      std::size_t used = 0;
      po.gradient_kernel_size = std::stoi(flags.kernel, &used);
      if (used != flags.kernel.size()) throw std::invalid_argument(flags.kernel);
    } catch (const std::exception&) {
      throw cli::UsageError("--kernel: '" + flags.kernel + "' is neither an odd size nor 'sobel'");
    }
  }
  std::string why;
  if (!po.IsValid(&why)) throw cli::UsageError(why);
  if (!fo.IsValid(&why)) throw cli::UsageError(why);

  const Projector projector(po);
  const LengthUnit unit = length_unit_from_name(flags.units);  // checked by the parser
  const Scene scene = load_scene(flags.scene, unit);
  const Projection projection = projector.project(scene);
  if (flags.target.empty()) {
    write_projection_png(output, projection, fo);
    std::cout << "wrote " << output << " (" << scene.objects[0].size() << " + "
              << scene.objects[1].size() << " points, scale " << projection.scale() << " px/unit)\n";
    return 0;
  }

  const Scene target = load_scene(flags.target, unit);
  const Projection goal = projector.project(target);
  Eigen::VectorXf dL_dU(static_cast<Eigen::Index>(projector.image_size()));
  double loss = 0;
  for (Eigen::Index k = 0; k < dL_dU.size(); ++k) {
    dL_dU[k] = projection.images()[k] - goal.images()[k];
    loss += 0.5 * double(dL_dU[k]) * dL_dU[k];
  }
  const ImageAxisGradients g = projector.image_axis_gradients(projection, dL_dU);
  const ProjectionGradient pose = projector.backward(scene, projection, dL_dU);
  using Kind = FigureRow::Kind;
  const std::vector<FigureRow> rows = {
      {Kind::kProjection, "scene", projection.images(), 0},
      {Kind::kProjection, "target", goal.images(), 0},
      {Kind::kSignedMap, "object 0 along image x", g.along_x, 0},
      {Kind::kSignedMap, "object 0 along image y", g.along_y, 0},
      {Kind::kSignedMap, "object 1 along image x", g.along_x, 1},
      {Kind::kSignedMap, "object 1 along image y", g.along_y, 1},
  };
  write_figure_png(output, po.resolution, rows, fo);
  std::cout << "wrote " << output << "\nL = " << loss << "\n";
  for (int i = 0; i < 2; ++i) {
    std::cout << "object " << i << ": dL/dt = (" << pose.translation[i].transpose()
              << ")  dL/dq(w,x,y,z) = (" << pose.rotation[i].transpose() << ")\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = spatialrel::cli;
  cli::App app("spatialrel_project", "SCENE.pcd -o OUT.png [options]", kDescription);
  Flags f;
  app.add_option("SCENE.pcd", f.scene, "scene file")->required();
  app.add_option("-o,--output", f.output, "PNG to write")->required()->type_name("FILE");
  app.add_option("--resolution", f.po.resolution, "image size")->type_name("H");
  app.add_option("--pixel-scale", f.fo.pixel_scale, "screen pixels per projection pixel")
      ->type_name("K");
  app.add_option("--gradient", f.target,
                 "also show the backward pass for the loss L = 1/2 sum (U - U_target)^2: rows "
                 "for the target's projection and the image-axis gradient maps along image x "
                 "and y of each object (red > 0, blue < 0), and print dL/d(pose) of both objects")
      ->type_name("TARGET.pcd");
  app.add_option("--kernel", f.kernel, "image-axis kernel: 3, 5, 7, ... (inverse distance) or sobel")
      ->type_name("K");
  app.add_flag("--differentiate-normalization", f.po.differentiate_normalization,
               "include the scene scale and centring in the gradient (default: constants, as "
               "the reference)");
  app.add_option("--units", f.units, "unit of the scene files' coordinates (converted to metres)")
      ->check(CLI::IsMember({"m", "cm", "mm"}))
      ->capture_default_str();
  return cli::run(app, argc, argv, [&] { return project(f); });
}
