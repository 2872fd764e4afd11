// Poses, object clouds, scenes and their files (scene.hpp, io.hpp).
//
// Points cross the boundary as (N, 3) arrays: a column-major 3 x N Eigen
// cloud has the memory of a C-ordered (N, 3) array, so clouds are returned
// as read-only views into the C++ objects (no copy) and read with one copy
// into the object that owns them. Clouds cannot be replaced in place (that
// would leave earlier views dangling); poses can.
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "common.hpp"
#include "spatialrel/imitation.hpp"
#include "spatialrel/io.hpp"

namespace spatialrel::python {

namespace {

Eigen::Vector3d vector3(const py::handle& v, const char* what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  if (!a || a.size() != 3) throw DataError(std::string(what) + ": expected 3 numbers");
  return Eigen::Vector3d(a.data()[0], a.data()[1], a.data()[2]);
}

Eigen::Vector4d vector4(const py::handle& v, const char* what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  if (!a || a.size() != 4) throw DataError(std::string(what) + ": expected 4 numbers (w, x, y, z)");
  return Eigen::Vector4d(a.data()[0], a.data()[1], a.data()[2], a.data()[3]);
}

Eigen::Matrix4d pose_matrix(const Pose& p) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = p.rotation_matrix();
  m.topRightCorner<3, 1>() = p.translation;
  return m;
}

Pose pose_from_matrix(const py::handle& matrix) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(matrix);
  if (!a || a.ndim() != 2 || !((a.shape(0) == 4 || a.shape(0) == 3) && a.shape(1) == 4)) {
    throw DataError("Pose.from_matrix: expected a 4 x 4 (or 3 x 4) rigid transform");
  }
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>> m(a.data(), a.shape(0), 4);
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if (!m.allFinite()) throw DataError("Pose.from_matrix: the matrix has NaN or infinite entries");
  const double orthogonality = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > 1e-5 || r.determinant() <= 0.0) {
    std::ostringstream why;
    why << "Pose.from_matrix: the upper 3 x 3 block is not a rotation (|R^T R - I| = " << orthogonality
        << ", det = " << r.determinant() << ")";
    throw DataError(why.str());
  }
  if (a.shape(0) == 4 && (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    throw DataError("Pose.from_matrix: the last row of a 4 x 4 rigid transform must be 0 0 0 1");
  }
  return Pose::FromQuaternion(Eigen::Quaterniond(r), m.topRightCorner<3, 1>());
}

Pose pose_from(const py::handle& value, const char* what) {
  if (py::isinstance<Pose>(value)) return value.cast<Pose>();
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (a && a.ndim() == 2) return pose_from_matrix(a);
  throw DataError(std::string(what) + ": expected a Pose or a 4 x 4 matrix");
}

std::string pose_repr(const Pose& p) {
  std::ostringstream s;
  s.precision(6);
  s << "Pose(translation=[" << p.translation[0] << ", " << p.translation[1] << ", " << p.translation[2]
    << "], rotation=[" << p.rotation.w() << ", " << p.rotation.x() << ", " << p.rotation.y() << ", "
    << p.rotation.z() << "])";
  return s.str();
}

// The load_scene convention: each object's frame at the centroid of its
// world-frame points (in double), identity rotation.
void centre_object(ObjectCloud* object, Pose* pose) {
  const Eigen::Vector3d c = object->points.cast<double>().rowwise().mean();
  *pose = Pose::Identity();
  pose->translation = c;
  object->points.colwise() -= c.cast<float>();
}

ObjectCloud object_from(const py::handle& value, const std::string& default_name) {
  if (py::isinstance<ObjectCloud>(value)) return value.cast<ObjectCloud>();
  ObjectCloud o;
  o.name = default_name;
  o.points = cloud_from_array(value, default_name);
  return o;
}

std::array<Pose, 2> two_poses(const py::handle& poses) {
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(poses);
  if (py::len(seq) != 2) throw DataError("poses: expected two poses, one per object");
  return {pose_from(seq[0], "poses[0]"), pose_from(seq[1], "poses[1]")};
}

py::tuple poses_tuple(const std::array<Pose, 2>& poses) {
  return py::make_tuple(poses[0], poses[1]);
}

}  // namespace

// Shared with the other binding files through these two functions.
py::tuple poses_to_python(const std::array<Pose, 2>& poses) { return poses_tuple(poses); }
std::array<Pose, 2> poses_from_python(const py::handle& poses) { return two_poses(poses); }

void bind_scene(py::module_& m) {
  // ------------------------------------------------------------------ Pose
  py::class_<Pose>(m, "Pose",
                   "A rigid pose: p_world = R(q / |q|) p_object + translation. The rotation is a raw "
                   "quaternion in (w, x, y, z) order (normalised on use).")
      .def(py::init([](const py::object& translation, const py::object& rotation) {
             Pose p;
             if (!translation.is_none()) p.translation = vector3(translation, "Pose: translation");
             if (!rotation.is_none()) p = Pose::FromWxyz(vector4(rotation, "Pose: rotation"), p.translation);
             return p;
           }),
           py::arg("translation") = py::none(), py::arg("rotation") = py::none())
      .def_static("identity", &Pose::Identity)
      .def_static(
          "from_axis_angle",
          [](const py::object& axis, double angle, const py::object& translation) {
            return Pose::FromAxisAngle(vector3(axis, "axis"), angle,
                                       translation.is_none() ? Eigen::Vector3d::Zero()
                                                             : vector3(translation, "translation"));
          },
          py::arg("axis"), py::arg("angle_rad"), py::arg("translation") = py::none(),
          "Rotation of angle_rad about axis (need not be unit), then translation.")
      .def_static("from_matrix", &pose_from_matrix, py::arg("matrix"),
                  "From a 4 x 4 (or 3 x 4) rigid transform.")
      .def_property(
          "translation", [](Pose& p) -> Eigen::Vector3d& { return p.translation; },
          [](Pose& p, const py::object& v) { p.translation = vector3(v, "Pose.translation"); },
          py::return_value_policy::reference_internal, "(3,) float64, a writable view into the pose")
      .def_property(
          "rotation", [](const Pose& p) -> Eigen::Vector4d { return p.wxyz(); },
          [](Pose& p, const py::object& v) { p = Pose::FromWxyz(vector4(v, "Pose.rotation"), p.translation); },
          "(4,) float64: the raw quaternion (w, x, y, z), a new array; assign to change it")
      .def_property_readonly(
          "quaternion", [](const Pose& p) -> Eigen::Vector4d { return p.wxyz().normalized(); },
          "The unit quaternion (w, x, y, z).")
      .def_property_readonly("matrix", &pose_matrix, "The 4 x 4 homogeneous transform (a new array).")
      .def("rotation_matrix", &Pose::rotation_matrix)
      .def("__repr__", &pose_repr)
      .def("__copy__", [](const Pose& p) { return p; })
      .def("__deepcopy__", [](const Pose& p, py::handle) { return p; })
      .def(py::pickle([](const Pose& p) { return py::make_tuple(p.translation, p.wxyz()); },
                      [](const py::tuple& t) {
                        return Pose::FromWxyz(t[1].cast<Eigen::Vector4d>(), t[0].cast<Eigen::Vector3d>());
                      }));
  m.def("motion_between", &motion_between, py::arg("from_pose"), py::arg("to_pose"),
        "The rigid motion (world frame) taking an object from one pose to the other.");

  // ----------------------------------------------------------- ObjectCloud
  py::class_<ObjectCloud>(m, "ObjectCloud", "One object: its points in its own frame and a name.")
      .def(py::init([](const py::object& points, const std::string& name) {
             ObjectCloud o;
             o.name = name;
             o.points = cloud_from_array(points, name.empty() ? "points" : name);
             return o;
           }),
           py::arg("points"), py::arg("name") = "")
      .def_readwrite("name", &ObjectCloud::name)
      .def_property_readonly(
          "points", [](py::object self) { return cloud_view(self.cast<const ObjectCloud&>().points, self); },
          "(N, 3) float32, object frame; a read-only view (np.array(...) copies)")
      .def("__len__", &ObjectCloud::size)
      .def("__repr__",
           [](const ObjectCloud& o) {
             return "ObjectCloud(name='" + o.name + "', " + std::to_string(o.size()) + " points)";
           })
      .def("__copy__", [](const ObjectCloud& o) { return o; })
      .def("__deepcopy__", [](const ObjectCloud& o, py::handle) { return o; });

  // ----------------------------------------------------------------- Scene
  py::class_<Scene>(m, "Scene",
                    "Two objects and their poses. Object 0 is the paper's o_m, object 1 o_n.")
      .def(py::init([](const py::object& object0, const py::object& object1, const py::object& poses,
                       const py::object& names) {
             Scene s;
             s.objects[0] = object_from(object0, "object0");
             s.objects[1] = object_from(object1, "object1");
             if (!names.is_none()) {
               const auto n = names.cast<std::vector<std::string>>();
               if (n.size() != 2) throw DataError("names: expected two names");
               s.objects[0].name = n[0];
               s.objects[1].name = n[1];
             }
             if (poses.is_none()) {
               for (int k = 0; k < 2; ++k) centre_object(&s.objects[k], &s.poses[k]);
             } else {
               s.poses = two_poses(poses);
             }
             s.validate();
             return s;
           }),
           py::arg("object0"), py::arg("object1"), py::arg("poses") = py::none(),
           py::arg("names") = py::none(),
           "Scene(points0, points1): two (N, 3) arrays (or ObjectClouds). Without poses the points "
           "are world-frame and each object's frame is put at its centroid, as load_scene does; "
           "with poses=(pose0, pose1) (Poses or 4 x 4 matrices) they are object-frame points.")
      .def_static(
          "from_labels",
          [](const py::object& points, const py::object& labels, const py::object& names) {
            const Eigen::Matrix3Xf all = cloud_from_array(points, "points");
            auto l = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(labels);
            if (!l || l.ndim() != 1 || l.shape(0) != all.cols()) {
              throw DataError("labels: expected one label (0 or 1) per point, " + std::to_string(all.cols()) +
                              " in all");
            }
            Eigen::Index counts[2] = {0, 0};
            for (py::ssize_t i = 0; i < l.shape(0); ++i) {
              const long long v = l.data()[i];
              if (v != 0 && v != 1) {
                throw DataError("point " + std::to_string(i) + " has label " + std::to_string(v) +
                                "; a scene labels its two objects 0 and 1");
              }
              ++counts[v];
            }
            Scene s;
            for (int k = 0; k < 2; ++k) {
              if (counts[k] == 0) throw DataError("no points with label " + std::to_string(k));
              s.objects[k].name = "object" + std::to_string(k);
              s.objects[k].points.resize(3, counts[k]);
            }
            Eigen::Index fill[2] = {0, 0};
            for (py::ssize_t i = 0; i < l.shape(0); ++i) {
              const int k = static_cast<int>(l.data()[i]);
              s.objects[k].points.col(fill[k]++) = all.col(i);
            }
            if (!names.is_none()) {
              const auto n = names.cast<std::vector<std::string>>();
              if (n.size() != 2) throw DataError("names: expected two names");
              s.objects[0].name = n[0];
              s.objects[1].name = n[1];
            }
            for (int k = 0; k < 2; ++k) centre_object(&s.objects[k], &s.poses[k]);
            s.validate();
            return s;
          },
          py::arg("points"), py::arg("labels"), py::arg("names") = py::none(),
          "One (N, 3) world-frame array and a label 0 or 1 per point, read as load_scene reads a "
          "scene file.")
      .def_property_readonly(
          "objects",
          [](py::object self) {
            Scene& s = self.cast<Scene&>();
            return py::make_tuple(py::cast(&s.objects[0], py::return_value_policy::reference_internal, self),
                                  py::cast(&s.objects[1], py::return_value_policy::reference_internal, self));
          },
          "(object0, object1): views into the scene")
      .def_property(
          "poses", [](const Scene& s) { return poses_tuple(s.poses); },
          [](Scene& s, const py::object& poses) { s.poses = two_poses(poses); },
          "(pose0, pose1): copies; assign a pair to change them")
      .def("pose", [](const Scene& s, int i) {
             if (i < 0 || i > 1) throw DataError("object index " + std::to_string(i) + " is not 0 or 1");
             return s.poses[static_cast<std::size_t>(i)];
           })
      .def("set_pose",
           [](Scene& s, int i, const py::object& pose) {
             if (i < 0 || i > 1) throw DataError("object index " + std::to_string(i) + " is not 0 or 1");
             s.poses[static_cast<std::size_t>(i)] = pose_from(pose, "pose");
           },
           py::arg("i"), py::arg("pose"))
      .def(
          "world_points",
          [](const Scene& s, int i) {
            if (i < 0 || i > 1) throw DataError("object index " + std::to_string(i) + " is not 0 or 1");
            return columns_to_rows(s.world_points(i));
          },
          py::arg("i"), "(N, 3) float32: object i's points in the world frame (a new array)")
      .def("validate", &Scene::validate, py::arg("origin") = "",
           "Raises DataError unless both objects have finite points, the quaternions are non-zero and "
           "the points do not all coincide.")
      .def("copy", [](const Scene& s) { return s; })
      .def("__copy__", [](const Scene& s) { return s; })
      .def("__deepcopy__", [](const Scene& s, py::handle) { return s; })
      .def("__repr__", [](const Scene& s) {
        return "Scene('" + s.objects[0].name + "' " + std::to_string(s.objects[0].size()) + " points, '" +
               s.objects[1].name + "' " + std::to_string(s.objects[1].size()) + " points)";
      });

  // ----------------------------------------------------------------- files
  py::enum_<PcdEncoding>(m, "PcdEncoding")
      .value("ascii", PcdEncoding::kAscii)
      .value("binary", PcdEncoding::kBinary)
      .value("binary_compressed", PcdEncoding::kBinaryCompressed);
  auto encoding_from = [](const py::object& v) {
    if (py::isinstance<py::str>(v)) {
      const std::string s = v.cast<std::string>();
      if (s == "ascii") return PcdEncoding::kAscii;
      if (s == "binary") return PcdEncoding::kBinary;
      if (s == "binary_compressed") return PcdEncoding::kBinaryCompressed;
      throw OptionsError("encoding: '" + s + "' is not one of ascii, binary, binary_compressed");
    }
    return v.cast<PcdEncoding>();
  };

  m.def(
      "load_scene",
      [](const py::object& path, const std::string& unit) {
        return load_scene(path_from(path), length_unit_from_name(unit));
      },
      py::arg("path"), py::arg("unit") = "m",
      "Reads a scene file (PCD with x y z label) whose coordinates are in `unit` ('m', 'cm', 'mm'), "
      "in metres. Each object's frame is at its centroid.");
  m.def(
      "save_scene",
      [encoding_from](const py::object& path, const Scene& scene, const py::object& encoding) {
        save_scene(path_from(path), scene, encoding_from(encoding));
      },
      py::arg("path"), py::arg("scene"), py::arg("encoding") = "binary",
      "Writes the world-frame points of both objects (x y z label), through a temporary file.");

  py::enum_<UpAxis>(m, "UpAxis")
      .value("z", UpAxis::kZ)
      .value("y", UpAxis::kY)
      .value("x", UpAxis::kX)
      .value("minus_z", UpAxis::kMinusZ)
      .value("minus_y", UpAxis::kMinusY)
      .value("minus_x", UpAxis::kMinusX);
  py::enum_<ObjectOrigin>(m, "ObjectOrigin")
      .value("as_is", ObjectOrigin::kAsIs)
      .value("bounding_box_center", ObjectOrigin::kBoundingBoxCenter)
      .value("bounding_box_bottom", ObjectOrigin::kBoundingBoxBottom);
  {
    OptionsClass<ObjectLoadOptions> o(m, "ObjectLoadOptions",
                                      "How load_object brings an object file into the object's frame "
                                      "(up axis, then scale or fit_to_size, then origin; meshes sampled last).");
    o.def_field("point_spacing", &ObjectLoadOptions::point_spacing)
        .def_field("seed", &ObjectLoadOptions::seed)
        .def_field("max_points", &ObjectLoadOptions::max_points)
        .def_field("scale", &ObjectLoadOptions::scale)
        .def_field("fit_to_size", &ObjectLoadOptions::fit_to_size)
        .def_field("up_axis", &ObjectLoadOptions::up_axis)
        .def_field("origin", &ObjectLoadOptions::origin);
  }
  py::class_<ObjectLoadSummary>(m, "ObjectLoadSummary")
      .def_readonly("format", &ObjectLoadSummary::format)
      .def_readonly("source_vertices", &ObjectLoadSummary::source_vertices)
      .def_readonly("source_faces", &ObjectLoadSummary::source_faces)
      .def_readonly("surface_area", &ObjectLoadSummary::surface_area)
      .def_readonly("applied_scale", &ObjectLoadSummary::applied_scale)
      .def_readonly("warnings", &ObjectLoadSummary::warnings)
      .def("__repr__", [](const ObjectLoadSummary& s) {
        return "ObjectLoadSummary(format='" + s.format + "', source_vertices=" + std::to_string(s.source_vertices) +
               ", source_faces=" + std::to_string(s.source_faces) + ", " + std::to_string(s.warnings.size()) +
               " warnings)";
      });
  m.def(
      "load_object",
      [](const py::object& path, const py::object& options, bool summary, const py::kwargs& kwargs) -> py::object {
        const ObjectLoadOptions o = options_from<ObjectLoadOptions>(options, kwargs, "load_object");
        const std::string p = path_from(path);
        ObjectLoadSummary s;
        ObjectCloud cloud;
        {
          py::gil_scoped_release release;
          cloud = load_object(p, o, &s);
        }
        if (summary) return py::make_tuple(std::move(cloud), std::move(s));
        return py::cast(std::move(cloud));
      },
      py::arg("path"), py::arg("options") = py::none(), py::kw_only(), py::arg("summary") = false,
      "Reads a point cloud (PCD, PLY) or samples a mesh (OBJ, STL, PLY, DAE, glTF, ...) into an "
      "ObjectCloud; keyword arguments set ObjectLoadOptions fields (point_spacing, seed, max_points, "
      "scale, fit_to_size, up_axis, origin). summary=True returns (cloud, ObjectLoadSummary).");
  m.def(
      "load_mesh",
      [](const py::object& path) {
        const TriangleMesh mesh = load_mesh(path_from(path));
        return py::make_tuple(columns_to_rows(Eigen::Matrix3Xd(mesh.vertices)),
                              columns_to_rows(Eigen::Matrix3Xi(mesh.faces)));
      },
      py::arg("path"), "A mesh file's triangles: (vertices (V, 3) float64, faces (F, 3) int32).");
  m.def(
      "sample_surface",
      [](const py::object& vertices, const py::object& faces, double spacing, std::uint64_t seed,
         std::size_t max_points) {
        TriangleMesh mesh;
        mesh.vertices = matrix3xd_from_array(vertices, "vertices");
        mesh.faces = matrix3xi_from_array(faces, "faces");
        for (Eigen::Index f = 0; f < mesh.faces.cols(); ++f) {
          for (int c = 0; c < 3; ++c) {
            const int v = mesh.faces(c, f);
            if (v < 0 || v >= mesh.vertices.cols()) {
              throw DataError("faces: face " + std::to_string(f) + " names vertex " + std::to_string(v) + " of " +
                              std::to_string(mesh.vertices.cols()));
            }
          }
        }
        Eigen::Matrix3Xf points;
        {
          py::gil_scoped_release release;
          points = sample_surface(mesh, spacing, seed, max_points);
        }
        return columns_to_rows(std::move(points));
      },
      py::arg("vertices"), py::arg("faces"), py::arg("spacing"), py::arg("seed") = 1,
      py::arg("max_points") = 5'000'000,
      "Uniform sampling by area at about one point per spacing^2: (N, 3) float32, the same for the same "
      "inputs on every platform.");
  m.def(
      "save_object_cloud",
      [encoding_from](const py::object& path, const ObjectCloud& object, const py::object& encoding) {
        save_object_cloud(path_from(path), object, encoding_from(encoding));
      },
      py::arg("path"), py::arg("object"), py::arg("encoding") = "binary",
      "Writes an object's points as a PCD with fields x y z.");
}

}  // namespace spatialrel::python
