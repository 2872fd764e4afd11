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

const char* const kUsage = R"(usage: spatialrel_project SCENE.pcd -o OUT.png [options]

Projects a scene file (PCD with x y z label) to the three orthogonal depth
images the network sees and writes them side by side: object 0 in red,
object 1 in green, blue empty, brighter = nearer the viewer's far side
(value = depth in pixels + 100).

  -o, --output FILE        PNG to write (required)
  --resolution H           image size (default 100)
  --pixel-scale K          screen pixels per projection pixel (default 3)
  --gradient TARGET.pcd    also show the backward pass for the loss
                           L = 1/2 sum (U - U_target)^2: rows for the target's
                           projection and the image-axis gradient maps along
                           image x and y of each object (red > 0, blue < 0),
                           and print dL/d(pose) of both objects
  --kernel K               image-axis kernel: 3, 5, 7, ... (inverse distance)
                           or sobel (default 5)
  --differentiate-normalization
                           include the scene scale and centring in the
                           gradient (default: constants, as the reference)
  -h, --help               this text
)";

int run(spatialrel::cli::Args& args) {
  using namespace spatialrel;
  const std::string output = args.value_or("output", "");
  ProjectionOptions po;
  po.resolution = static_cast<int>(args.integer_or("resolution", po.resolution));
  const std::string kernel = args.value_or("kernel", "5");
  if (kernel == "sobel") {
    po.gradient_kernel = GradientKernel::kSobel;
    po.gradient_kernel_size = 3;
  } else {
    try {
      po.gradient_kernel_size = std::stoi(kernel);
    } catch (const std::exception&) {
      throw cli::UsageError("--kernel: '" + kernel + "' is neither an odd size nor 'sobel'");
    }
  }
  po.differentiate_normalization = args.flag("differentiate-normalization");
  FigureOptions fo;
  fo.pixel_scale = static_cast<int>(args.integer_or("pixel-scale", fo.pixel_scale));
  const auto target_path = args.value("gradient");
  const auto files = args.positionals(1, 1);
  if (output.empty()) throw cli::UsageError("-o OUT.png is required");
  std::string why;
  if (!po.IsValid(&why)) throw cli::UsageError(why);
  if (!fo.IsValid(&why)) throw cli::UsageError(why);

  const Projector projector(po);
  const Scene scene = load_scene(files[0]);
  const Projection projection = projector.project(scene);
  if (!target_path) {
    write_projection_png(output, projection, fo);
    std::cout << "wrote " << output << " (" << scene.objects[0].size() << " + "
              << scene.objects[1].size() << " points, scale " << projection.scale() << " px/unit)\n";
    return 0;
  }

  const Scene target = load_scene(*target_path);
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

int main(int argc, char** argv) { return spatialrel::cli::run(argc, argv, kUsage, run); }
