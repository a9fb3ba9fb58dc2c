"""How well the Panda's 43 spheres cover its collision meshes: a fit-error table.

    python benchmarks/panda_spheres_fit.py

`afstik.scene.panda_spheres` covers the capsules of example-robot-data's
``panda_collision.urdf``. This measures them against the other model, the
collision meshes of ``panda.urdf`` (the geometry MuJoCo collides), at the
reference posture: for every vertex of each moving link's mesh, its signed
distance to the union of the spheres (negative: inside), in mm. The meshes are
assigned to links differently from the capsules, so the table judges the
union of all spheres; the finger boxes of ``panda.urdf`` are left out.
"""

from __future__ import annotations

import numpy as np


def main() -> None:
    import pinocchio as pin

    from afstik.kinematics.urdf import example_robot_data_root, load_robot
    from afstik.scene.body import panda_spheres

    robot = load_robot("panda")
    model = robot.model
    share = example_robot_data_root().parent.parent
    geom = pin.buildGeomFromUrdf(
        model, str(robot.urdf_path), pin.GeometryType.COLLISION, package_dirs=[str(share)]
    )
    spheres = panda_spheres(robot)
    data = model.createData()
    pin.framesForwardKinematics(model, data, robot.q_ref)
    gdata = geom.createData()
    pin.updateGeometryPlacements(model, data, geom, gdata)
    centres = np.array(
        [
            data.oMf[model.getFrameId(f)].act(c)
            for f, c in zip(spheres.frames, spheres.centres, strict=True)
        ]
    )
    print("| mesh | vertices | largest signed distance to the spheres (mm) | vertices outside |")
    print("|---|---|---|---|")
    for ob, M in zip(geom.geometryObjects, gdata.oMg, strict=True):
        if ob.parentJoint == 0 or not hasattr(ob.geometry, "vertices"):
            continue
        V = np.asarray(ob.geometry.vertices()) @ M.rotation.T + M.translation
        gap = (np.linalg.norm(V[:, None] - centres[None], axis=2) - spheres.radii).min(axis=1)
        print(f"| {ob.name} | {len(V)} | {1e3 * gap.max():.1f} | {100 * (gap > 0).mean():.1f} % |")


if __name__ == "__main__":
    main()
