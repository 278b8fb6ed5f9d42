"""Scene objects from robosuite's library and from a user's mesh or MJCF: built with their
scale and mass, grasped where their geometry says, lifted by the contact physics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sapomdp.config import load
from sapomdp.errors import UserError
from sapomdp.robot.robosuite_arm import RobosuiteArm

pytestmark = pytest.mark.slow


def _box_obj(path: Path, half: tuple[float, float], height: float) -> Path:
    """An OBJ box ``2·half[0]`` × ``2·half[1]`` × ``height`` m standing on its mesh origin."""
    hx, hy = half
    vertices = [(x, y, z) for x in (-hx, hx) for y in (-hy, hy) for z in (0.0, height)]
    quads = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    lines = [f"v {x} {y} {z}" for x, y, z in vertices]
    lines += [f"f {a} {b} {c}\nf {a} {c} {d}" for a, b, c, d in quads]
    path.write_text("\n".join(lines) + "\n")
    return path


def _cup_mjcf(path: Path) -> Path:
    path.write_text(
        '<mujoco model="cup"><worldbody><body name="cup"><joint type="free"/>'
        '<geom type="cylinder" size="0.022 0.035" rgba="0.2 0.4 0.8 1" density="600"/>'
        "</body></worldbody></mujoco>"
    )
    return path


def test_library_and_file_objects_are_grasped_and_lifted(tmp_path: Path) -> None:
    box = _box_obj(tmp_path / "box.obj", (0.015, 0.02), 0.06)
    cup = _cup_mjcf(tmp_path / "cup.xml")
    objects = (
        f'[{{name="can", position=[0.55, 0.0, 0.83], model="can", mass=0.15}}, '
        f'{{name="box", position=[0.72, -0.2, 0.83], file="{box}", mass=0.05}}, '
        f'{{name="cup", position=[0.72, 0.05, 0.83], file="{cup}", scale=0.9}}]'
    )
    config = load(
        None,
        [
            'robot.name="Panda"',
            f"scene.objects={objects}",
            'scene.default_goal="can"',
            "operator.kind=silent",
        ],
    )
    arm = RobosuiteArm.from_config(config)
    try:
        model = arm.mj_model
        bodies = arm._object_bodies
        assert float(model.body_mass[bodies["can"]]) == pytest.approx(0.15, rel=1e-3)
        assert float(model.body_mass[bodies["box"]]) == pytest.approx(0.05, rel=1e-3)
        cup_model = arm._env.scene_objects["cup"]
        # scaled 0.9: the cylinder is 2 × 0.9 × 2.2 cm across and 2 × 0.9 × 3.5 cm tall
        assert cup_model.grasp_width_m == pytest.approx(0.0396, abs=1e-4)
        assert cup_model.height_m == pytest.approx(0.063, abs=1e-4)
        for name in ("can", "box", "cup"):
            arm.reset(arm.objects_ws[name] + np.array([0.0, 0.0, 0.08]))
            for _ in arm.grasp_steps(name):
                pass
            outcome = arm.grasp_outcome()
            assert outcome.held, name
            assert outcome.lift_height_m is not None and outcome.lift_height_m >= 0.05, name
    finally:
        arm.close()


def test_a_mesh_that_does_not_load_is_one_line(tmp_path: Path) -> None:
    from sapomdp.config import SceneObject
    from sapomdp.robot.table_env import make_scene_object

    broken = tmp_path / "broken.stl"
    broken.write_text("this is not a mesh\n")
    spec = SceneObject("cup", (0.6, 0.0, 0.83), file=str(broken))
    with pytest.raises(UserError, match=r"^scene object 'cup': .*broken.stl does not load \(") as e:
        make_scene_object("cup", spec=spec)
    assert "\n" not in str(e.value)
