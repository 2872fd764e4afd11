// Projects a two-box scene, pulls a loss gradient back to the poses, imitates
// and writes and reads the result file poses.json, using only the installed
// headers and library.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include <spatialrel/imitation.hpp>
#include <spatialrel/imitation_io.hpp>
#include <spatialrel/model_file.hpp>
#include <spatialrel/projection.hpp>
#include <spatialrel/scene.hpp>

int main() {
  spatialrel::Scene scene;
  // Two boxes sampled on a 1 cm grid: a 30 cm base and a 10 cm box on top.
  auto grid_box = [](float sx, float sy, float sz) {
    const int nx = static_cast<int>(sx / 0.01f) + 1, ny = static_cast<int>(sy / 0.01f) + 1,
              nz = static_cast<int>(sz / 0.01f) + 1;
    Eigen::Matrix3Xf pts(3, nx * ny * nz);
    int k = 0;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j)
        for (int l = 0; l < nz; ++l) pts.col(k++) = Eigen::Vector3f(i, j, l) * 0.01f;
    return pts;
  };
  scene.objects[0].points = grid_box(0.3f, 0.3f, 0.2f);
  scene.objects[1].points = grid_box(0.1f, 0.1f, 0.1f);
  scene.poses[1].translation = Eigen::Vector3d(0.1, 0.1, 0.2);

  const spatialrel::Projector projector;
  const spatialrel::Projection projection = projector.project(scene);
  int occupied = 0;
  for (float v : projection.images()) occupied += v > 0;
  // dL/dU = 1 on every pixel of the top view of object 1.
  Eigen::VectorXf grad = Eigen::VectorXf::Zero(static_cast<Eigen::Index>(projector.image_size()));
  for (int k = 0; k < 100 * 100; ++k) grad[100 * 100 + k] = 1.0f;
  const spatialrel::ProjectionGradient g = projector.backward(scene, projection, grad);
  std::cout << "occupied pixels " << occupied << ", dL/dt1 = " << g.translation[1].transpose()
            << "\n";
  // Raising the box makes it nearer in the top view (smaller value): dL/dz < 0.
  if (occupied == 0 || !(g.translation[1].z() < 0)) {
    std::cerr << "unexpected result\n";
    return 1;
  }
  // The imitator through the installed package: an untrained 32 px network
  // stands in for a trained model; a few iterations from the given scene.
  spatialrel::ModelFile model{spatialrel::Network(spatialrel::NetworkArchitecture::Paper(32)), {}, {},
                              std::nullopt, {}};
  model.projection.resolution = 32;
  spatialrel::Scene test = scene;
  test.poses[1].translation = Eigen::Vector3d(0.4, 0.1, 0.0);
  spatialrel::ImitationOptions options;
  options.refinement.max_iterations = 2;
  options.candidates.enabled = false;
  const spatialrel::ImitationSummary imitation = spatialrel::imitate(model, scene, test, options);
  std::cout << "imitation: " << imitation.BriefReport() << "\n";
  if (!std::isfinite(imitation.final_distance) || imitation.cost_evaluations < 2) {
    std::cerr << "unexpected imitation result\n";
    return 1;
  }
  // The result file a robot reads back (poses.json of spatialrel_imitate).
  const std::string poses = (std::filesystem::temp_directory_path() /
                             ("spatialrel_consumer_poses_" + std::to_string(::getpid()) + ".json"))
                                .string();
  spatialrel::ImitationRun run;
  run.reference_file = "scene";
  run.test_file = "test";
  run.options = options;
  spatialrel::write_imitation_poses(poses, imitation, run);
  const spatialrel::ImitationRecord record = spatialrel::read_imitation_poses(poses);
  std::filesystem::remove(poses);
  if ((record.objects[1].final_pose.translation - imitation.final_poses[1].translation).norm() > 1e-12) {
    std::cerr << "poses.json did not read back\n";
    return 1;
  }
  // Poses in Eigen's types: the motion applied to the initial pose gives the final one.
  const Eigen::Isometry3d motion = imitation.motions[1].isometry();
  const Eigen::Isometry3d initial = imitation.initial_poses[1].isometry();
  const spatialrel::Pose& final_of_1 = imitation.final_poses[1];  // Eigen::Quaterniond + Eigen::Vector3d
  const Eigen::Isometry3d final_pose(Eigen::Translation3d(final_of_1.translation) * final_of_1.rotation.normalized());
  if (!(motion * initial).matrix().isApprox(final_pose.matrix(), 1e-9)) {
    std::cerr << "motion * initial pose is not the final pose\n";
    return 1;
  }
  std::cout << "consumer ok\n";
  return 0;
}
