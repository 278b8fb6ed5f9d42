"""Per-substep work robosuite repeats or spreads over many small steps, done once or lean.

robosuite runs its controllers in Python at every 2 ms physics substep (50 per 10 Hz control
step, about 0.67 ms of CPU each on the shared machine). Parts of that are pure overhead,
and each function here removes one while every torque, and so every trajectory, stays the
same bit for bit (checked: joint positions and velocities of a patched and an unpatched arm
side by side, and the bytes of a Sawyer demo's episode.jsonl):

- :func:`hold_gripper_output`: robosuite's gripper controller maps its goal (set once per
  control step) onto the actuators' range at every substep, with array building around it
  (about 40 us a substep); with no interpolator the result is the same until the next goal.
- :func:`lean_reference_update`: the arm controller's per-substep reference update (grip-site
  pose, velocity and Jacobians) calls ``mj_jacSite`` four times through robosuite's name
  lookups and copies; one call gives both Jacobians, and the same products with ``qvel`` give
  the same velocities.
- :func:`hold_fixed_base_origin`: the composite controller reads the base site's pose twice
  per substep (by name, copied) to set the arm controller's origin; a fixed base's site never
  moves, so the origin set once per controller is the one it would set every time.

These are instance-level patches (a subclass swapped in), applied after each ``env.reset``
since robosuite rebuilds its controllers there.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def hold_gripper_output(controller: Any) -> None:
    """Compute the gripper controller's actuator command once per goal: robosuite's
    ``SimpleGripController`` maps its goal linearly onto the actuators' range at every substep,
    reading nothing else when it has no interpolator (the only case patched). Idempotent."""
    base = type(controller)
    if getattr(controller, "interpolator", None) is not None or base.__name__.startswith("Held"):
        return
    held: list[Any] = [None]

    def set_goal(self: Any, action: Any, set_qpos: Any = None) -> None:
        base.set_goal(self, action, set_qpos)
        held[0] = None

    def run_controller(self: Any) -> Any:
        if held[0] is None:
            held[0] = base.run_controller(self)
        return held[0]

    controller.__class__ = type(
        f"Held{base.__name__}", (base,), {"set_goal": set_goal, "run_controller": run_controller}
    )


def lean_reference_update(controller: Any) -> None:
    """Update an arm controller's single reference site (position, rotation, linear and
    angular velocity, Jacobians over its joints) with one ``mj_jacSite`` and no name lookups:
    the values robosuite's ``Controller._update_single_reference`` computes (the same
    Jacobian, the same ``np.dot`` with ``qvel``, the same columns). Controllers with several
    reference sites keep robosuite's. Idempotent."""
    import mujoco

    base = type(controller)
    if controller.num_ref_sites != 1 or base.__name__.startswith("Lean"):
        return
    sim = controller.sim
    model, data = sim.model._model, sim.data._data
    site = sim.model.site_name2id(controller.ref_name)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    columns = controller.qvel_index

    def update_single_reference(self: Any, name: str, index: int) -> None:
        self.ref_pos[:] = data.site_xpos[site]
        self.ref_ori_mat[:, :] = data.site_xmat[site].reshape(3, 3)
        mujoco.mj_jacSite(model, data, jacp, jacr, site)
        self.ref_pos_vel[:] = np.dot(jacp, data.qvel)
        self.ref_ori_vel[:] = np.dot(jacr, data.qvel)
        self.J_pos[:, :] = jacp[:, columns]
        self.J_ori[:, :] = jacr[:, columns]
        self.J_full[:3] = self.J_pos
        self.J_full[3:] = self.J_ori

    controller.__class__ = type(
        f"Lean{base.__name__}", (base,), {"_update_single_reference": update_single_reference}
    )


def hold_fixed_base_origin(composite: Any) -> None:
    """Set each arm controller's origin (its base site's pose) once per controller object
    instead of twice per substep; only for robosuite's ``FixedBaseRobot``, whose base is
    welded to the world (the caller checks). Idempotent."""
    base = type(composite)
    if base.__name__.startswith("FixedOrigin"):
        return
    updated: list[Any] = []  # the controllers whose origin is set (held: no id reuse)

    def update_once(self: Any) -> None:
        controllers = [self.part_controllers[arm] for arm in self.arms]
        if len(controllers) != len(updated) or any(
            a is not b for a, b in zip(controllers, updated, strict=True)
        ):
            base.update_state(self)
            updated[:] = controllers

    composite.__class__ = type(
        f"FixedOrigin{base.__name__}", (base,), {"update_state": update_once}
    )
