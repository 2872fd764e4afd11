"""Builds a spatialrel scene from Open3D or trimesh meshes - a can standing in
a bowl-like cup, made from each library's primitives - and asks the oracle and
the metric about it. Uses Open3D if it is installed, else trimesh, else says
so and exits 0 (an example, not a test).

    python3 examples/python/from_open3d.py
"""
import sys

import numpy as np

import spatialrel


def meshes_from_open3d():
    import open3d as o3d

    cup = o3d.geometry.TriangleMesh.create_cylinder(radius=0.06, height=0.08, resolution=40)
    can = o3d.geometry.TriangleMesh.create_cylinder(radius=0.025, height=0.1, resolution=30)
    # Open3D centres its cylinders at the origin along z.
    cup.translate((0, 0, 0.04))
    can.translate((0, 0, 0.05 + 0.004))
    # An open cup: drop the triangles of the top cap.
    top = np.asarray(cup.vertices)[np.asarray(cup.triangles)][:, :, 2].min(axis=1) > 0.08 - 1e-6
    cup.remove_triangles_by_mask(top)
    return [(np.asarray(m.vertices), np.asarray(m.triangles)) for m in (cup, can)]


def meshes_from_trimesh():
    import trimesh

    cup = trimesh.creation.cylinder(radius=0.06, height=0.08, sections=40)
    can = trimesh.creation.cylinder(radius=0.025, height=0.1, sections=30)
    cup.apply_translation((0, 0, 0.04))
    can.apply_translation((0, 0, 0.05 + 0.004))
    top = cup.triangles[:, :, 2].min(axis=1) > 0.08 - 1e-6
    cup.update_faces(~top)
    return [(np.asarray(m.vertices), np.asarray(m.faces)) for m in (cup, can)]


def main():
    for name, make in (("Open3D", meshes_from_open3d), ("trimesh", meshes_from_trimesh)):
        try:
            meshes = make()
        except ImportError:
            continue
        break
    else:
        print("neither Open3D nor trimesh is installed (pip install open3d, or pip install trimesh); nothing to do")
        return 0
    # Each mesh sampled at 3 mm by spatialrel's sampler (world-frame points).
    clouds = [spatialrel.sample_surface(v, f, spacing=0.003, seed=1) for v, f in meshes]
    scene = spatialrel.Scene(clouds[0], clouds[1], names=["cup", "can"])
    print(f"scene from {name} meshes: {scene}")
    print("oracle:", spatialrel.judge_relation(scene).brief_report())
    model = spatialrel.Model.load()
    print(f"embedding: {model.embed(scene)[:4].round(3)} ... ({model.embedding_size} values)")
    # A scene can also come from a library's own point cloud, e.g. Open3D's
    # np.asarray(pcd.points): any (N, 3) array works.
    moved = spatialrel.Scene(clouds[0], clouds[1] + np.array([0.15, 0.0, -0.004]), names=["cup", "can"])
    print("moved beside it:", spatialrel.judge_relation(moved).brief_report(),
          f"(metric distance to the first: {model.distance(scene, moved):.3f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
