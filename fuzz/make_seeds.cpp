// Writes the seed corpora of the fuzz targets into DIR/<target>/ (run by
// `scripts/fuzz.sh --seeds`; the output is committed as fuzz/corpus/).
// Scene files and model files come from the library's own writers; PLY
// clouds and the dataset's text files have no writer in the library and are
// written here in the formats their readers document.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "spatialrel/io.hpp"
#include "spatialrel/model_file.hpp"

namespace fs = std::filesystem;
using namespace spatialrel;

namespace {

void write(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A few points on the corners and edges of an axis-aligned box.
Eigen::Matrix3Xf box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, int per_edge) {
  Eigen::Matrix3Xf p(3, 12 * per_edge);
  int n = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int corner = 0; corner < 4; ++corner) {
      for (int k = 0; k < per_edge; ++k) {
        const float t = per_edge == 1 ? 0.f : static_cast<float>(k) / static_cast<float>(per_edge - 1);
        Eigen::Vector3f q;
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        q[axis] = lo[axis] + t * (hi[axis] - lo[axis]);
        q[a1] = (corner & 1) ? hi[a1] : lo[a1];
        q[a2] = (corner & 2) ? hi[a2] : lo[a2];
        p.col(n++) = q;
      }
    }
  }
  return p;
}

Scene small_scene(float lift) {
  Scene s;
  s.objects[0].points = box({-0.1f, -0.1f, 0.f}, {0.1f, 0.1f, 0.05f}, 2);
  s.objects[1].points = box({-0.03f, -0.03f, 0.f}, {0.03f, 0.03f, 0.08f}, 2);
  s.poses[1].translation = Eigen::Vector3d(0.0, 0.0, 0.05 + lift);
  return s;
}

void scene_seeds(const fs::path& dir) {
  const struct {
    const char* target;
    PcdEncoding encoding;
  } kinds[] = {{"scene_pcd_ascii", PcdEncoding::kAscii},
               {"scene_pcd_binary", PcdEncoding::kBinary},
               {"scene_pcd_compressed", PcdEncoding::kBinaryCompressed}};
  for (const auto& k : kinds) {
    fs::create_directories(dir / k.target);
    save_scene((dir / k.target / "on_top.pcd").string(), small_scene(0.f), k.encoding);
    save_scene((dir / k.target / "above.pcd").string(), small_scene(0.2f), k.encoding);
  }
  // Other field types and an extra field: what other tools write.
  write(dir / "scene_pcd_ascii" / "double_uchar.pcd",
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb label\n"
        "SIZE 8 8 8 4 1\nTYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH 4\nHEIGHT 1\n"
        "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n0 0 0 0 0\n0.1 0 0 0 0\n0 0 0.2 0 1\n"
        "0.1 0.1 0.3 0 1\n");
}

void ply_seeds(const fs::path& dir) {
  const fs::path d = dir / "object_ply";
  write(d / "cloud_ascii.ply",
        "ply\nformat ascii 1.0\ncomment a cloud\nelement vertex 4\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
                    "property double y\nproperty double z\nproperty uchar intensity\nend_header\n";
  for (int v = 0; v < 3; ++v) {
    for (int k = 0; k < 3; ++k) {
      const double x = v == k ? 0.5 : 0.0;
      bin.append(reinterpret_cast<const char*>(&x), 8);
    }
    bin.push_back(static_cast<char>(10 * v));
  }
  write(d / "cloud_binary.ply", bin);
  write(d / "tetrahedron_mesh.ply",
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n0.1 0 0\n0 0.1 0\n0 0 0.1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
}

// The model target reads byte 0 as a switch (fuzz_load_model.cpp): odd, the
// rest is a whole file; even, the rest is a payload it frames itself (as the
// current version; 2 in the byte would announce version 1).
void model_seeds(const fs::path& dir) {
  NetworkArchitecture a;
  a.resolution = 8;  // the smallest a projection allows
  a.views = 3;
  a.channels_per_view = 2;
  a.view_layers = {LayerSpec::Conv(2, 2), LayerSpec::Elu(), LayerSpec::MaxPool()};
  a.fusion_layers = {LayerSpec::Dense(3), LayerSpec::Elu(), LayerSpec::Dropout(0.5)};
  ModelFile m{Network(a, 7), {{"training.loss", "softmax"}}, {"seed corpus", 12, 7}, std::nullopt, {}};
  m.projection.resolution = a.resolution;
  const fs::path d = dir / "model";
  fs::create_directories(d);
  const fs::path tmp = d / "tmp.srm";
  for (int with_optimizer = 0; with_optimizer < 2; ++with_optimizer) {
    if (with_optimizer) {
      OptimizerOptions o;
      o.type = OptimizerOptions::Type::kAdam;
      m.optimizer = Optimizer(o, m.network.parameter_count());
    }
    save_model(tmp.string(), m);
    const std::string file = read(tmp);
    const std::string name = with_optimizer ? "adam" : "plain";
    write(d / (name + "_file.bin"), std::string(1, '\1') + file);
    // The payload lies between the 24-byte header and the 8-byte checksum.
    write(d / (name + "_payload.bin"), std::string(1, '\0') + file.substr(24, file.size() - 32));
  }
  fs::remove(tmp);
}

// Names as in fuzz/dataset_names.hpp.
void dataset_seeds(const fs::path& dir) {
  write(dir / "dataset_scenes" / "scenes.txt",
        "scene;t;q2;q1\nbox_can_0;0.0,0.0,0.1;1,0,0,0;\n"
        "bowl_can_1;0.01,-0.02,0.004;0.9238795,0,0.3826834,0;1,0,0,0\n"
        "tray_mug_2;0.3,0,0;1,0,0,0\n");
  write(dir / "dataset_scenes" / "crlf.txt", "scene;t;q2;q1\r\ncan_box_3; 1e-2 , 0 , 0.2 ;0,0,0,1;\r\n");
  write(dir / "dataset_labels" / "labels.tsv",
        "scene\tlabel\nbox_can_0\t0\nbowl_can_1\t2\ntray_mug_2\t4\ncan_box_3\t0\n");
  write(dir / "dataset_labels" / "unknown.tsv", "scene\tlabel\r\nmug_tray_4\t6\r\nnot_a_scene_9\t1\r\n");
  write(dir / "dataset_split" / "train.txt", "box_can_0\nbowl_can_1\ntray_mug_2\n");
  write(dir / "dataset_split" / "test.txt", "can_box_3\r\n\r\n  mug_tray_4  \r\nbowl_mug_5");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_make_seeds DIR\n";
    return 2;
  }
  try {
    const fs::path dir(argv[1]);
    scene_seeds(dir);
    ply_seeds(dir);
    model_seeds(dir);
    dataset_seeds(dir);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
