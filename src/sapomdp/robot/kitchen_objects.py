"""The three table objects of the paper's scene as robosuite objects: bowl, spoon, lemon.

The bowl and the spoon are composite bodies built from MuJoCo primitives; the lemon is
robosuite's own lemon model (``objects/lemon.xml``), scaled to a real lemon's size. Every object
is a free body (a free joint) with a plausible real mass and friction, so the Sawyer's Rethink
gripper (or any robosuite arm's) can pick it up by friction alone (see
:mod:`sapomdp.robot.osc_grasp`).

Each object says where it rests and where it is grasped (:class:`GraspableObject`):

* ``rest_height_m``: height of the body origin above the table top when the object rests, m;
* ``pad_point_obj``: where the midpoint of the finger pads' lower edges goes at the grasp pose,
  in the object frame (body origin, axes of the body; m); the arm puts its grip site above it
  by its own gripper's pad depth (:class:`~sapomdp.robot.robosuite_arm.GripperGeometry`). Every
  gripper points down and closes its fingers along the world y axis, so every grasp point faces
  a feature whose width along y (``grasp_width_m``) lies within the fingers' reach (the
  Rethink gripper: 1.3 cm fully closed .. 5.9 cm open between the pads; its pads reach 3.3 cm
  up from their lower edges, its fingertips 4 mm below them);
* ``deep_pad_point_obj``: the same, as deep as the object allows the pads to go, for fingers
  hinged at torque-limited knuckles (the JACO hand), which squeeze hardest near the knuckle
  and whose curled tips can carry an object from below; the pad point where nothing allows
  deeper.

All sizes are in m, masses in kg. Frictions are MuJoCo's (sliding, torsional m, rolling m); the
fingers' own collision geoms have friction 0 and MuJoCo takes the larger of the two, so an
object's friction is the friction of its contact with the finger pads.

This module imports robosuite at import time; import it only through
:mod:`sapomdp.robot.table_env` (which :class:`~sapomdp.robot.robosuite_arm.RobosuiteArm` loads
lazily).
"""

from __future__ import annotations

import math
from typing import Any, Protocol

from sapomdp.robot.robosuite_runtime import import_robosuite

import_robosuite()

from robosuite.models.objects import BoxObject, CompositeObject, MujocoXMLObject  # noqa: E402
from robosuite.utils.mjcf_utils import add_to_dict, xml_path_completion  # noqa: E402

#: Colours (RGBA) of the untinted objects.
BOWL_RGBA = (0.93, 0.93, 0.88, 1.0)
SPOON_RGBA = (0.72, 0.74, 0.78, 1.0)
MARKER_RGBA = (0.6, 0.6, 0.6, 1.0)

#: Contact friction (sliding, torsional m, rolling m) against the rubber finger pads and the
#: table: glazed ceramic, stainless steel, lemon peel.
BOWL_FRICTION = (0.7, 0.005, 0.0001)
SPOON_FRICTION = (0.6, 0.005, 0.0001)
LEMON_FRICTION = (0.9, 0.005, 0.0001)

#: Masses, kg: a 17 cm wide-rimmed melamine/ceramic bowl, a steel serving spoon, a lemon.
BOWL_MASS = 0.2
SPOON_MASS = 0.04
LEMON_MASS = 0.1

#: Contact softness of the composite objects (MuJoCo solref: time constant s, damping ratio).
_SOLREF = (0.01, 1.0)

Point3 = tuple[float, float, float]


class GraspableObject(Protocol):
    """What the scene and the grasp need to know about an object besides its MJCF."""

    @property
    def rest_height_m(self) -> float:
        """Height of the body origin above the table top when the object rests on it, m."""
        ...

    @property
    def pad_point_obj(self) -> Point3:
        """The midpoint of the finger pads' lower edges at the grasp pose, object frame, m."""
        ...

    @property
    def deep_pad_point_obj(self) -> Point3:
        """The lowest the pads' lower edges may go at the grasp pose, object frame, m (the pad
        point where nothing allows deeper)."""
        ...

    @property
    def grasp_width_m(self) -> float:
        """Width along y of what the fingers close on, m (must pass between the open pads)."""
        ...

    @property
    def footprint_radius_m(self) -> float:
        """Radius of the smallest vertical cylinder about the body origin that holds the
        object, m (what it needs of the table)."""
        ...


def _box_volume(half_sizes: tuple[float, ...]) -> float:
    return 8.0 * half_sizes[0] * half_sizes[1] * half_sizes[2]


class _Geoms:
    """The keyword lists robosuite's :class:`CompositeObject` takes, and their total volume."""

    def __init__(self, rgba: tuple[float, float, float, float], friction: Point3) -> None:
        self.args: dict[str, Any] = {}
        self.volume_m3 = 0.0
        self._rgba = rgba
        self._friction = friction

    def add(
        self,
        geom_type: str,
        location: Point3,
        quat: tuple[float, ...],
        size: tuple[float, ...],
        name: str,
        volume_m3: float,
    ) -> None:
        """Append one visual+collision geom (condim 4) of ``volume_m3`` (for its mass)."""
        add_to_dict(
            dic=self.args,
            geom_types=geom_type,
            geom_locations=location,
            geom_quats=quat,
            geom_sizes=size,
            geom_names=name,
            geom_rgbas=self._rgba,
            geom_materials=None,
            geom_frictions=self._friction,
            geom_condims=4,
        )
        self.volume_m3 += volume_m3

    def add_ring(
        self,
        name: str,
        start_rz: tuple[float, float],
        end_rz: tuple[float, float],
        thickness: float,
        panels: int,
    ) -> None:
        """A surface of revolution made of ``panels`` flat boxes: each panel's mid-plane runs
        from radius/height ``start_rz`` to ``end_rz`` (m, object frame); a horizontal ring
        (equal heights) is a flange. Panel 0 faces +x, so with ``panels`` a multiple of 4 one
        panel faces +y squarely. Neighbouring panels overlap slightly at the outer edge."""
        (r0, z0), (r1, z1) = start_rz, end_rz
        tilt = math.atan2(r1 - r0, z1 - z0)  # from vertical, outwards
        length = math.hypot(r1 - r0, z1 - z0)
        mid_r, mid_z = (r0 + r1) / 2.0, (z0 + z1) / 2.0
        half_w = 1.05 * math.pi * max(r0, r1) / panels
        half_sizes = (thickness / 2.0, half_w, length / 2.0)
        q_tilt = (math.cos(tilt / 2), 0.0, math.sin(tilt / 2), 0.0)
        for i in range(panels):
            phi = 2.0 * math.pi * i / panels
            q_yaw = (math.cos(phi / 2), 0.0, 0.0, math.sin(phi / 2))
            self.add(
                "box",
                (mid_r * math.cos(phi), mid_r * math.sin(phi), mid_z),
                _quat_mul(q_yaw, q_tilt),
                half_sizes,
                f"{name}{i}",
                _box_volume(half_sizes),
            )

    def density_for(self, mass_kg: float) -> float:
        """The uniform density (kg/m³) that gives the geoms added so far ``mass_kg``."""
        return mass_kg / self.volume_m3

    def composite_args(self, mass_kg: float) -> dict[str, Any]:
        """The :class:`CompositeObject` keywords of a free body made of these geoms, of
        ``mass_kg`` in all, with the kitchen objects' contact stiffness."""
        return {
            "locations_relative_to_center": True,
            "joints": "default",
            "obj_types": "all",
            "density": self.density_for(mass_kg),
            "solref": _SOLREF,
            **self.args,
        }


def _quat_mul(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float, float]:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


class BowlObject(CompositeObject):
    """A wide-rimmed bowl: a foot disc, a flared lower wall, a steep upper wall and a flat rim
    (flange), all rings of MuJoCo boxes.

    The gripper takes it by the rim on its +y side, one finger inside the bowl against the
    steep upper wall, the other outside against the rim's edge: the pinch is about 2.4 cm wide,
    which the Rethink fingers (1.3 cm fully closed) squeeze with about 15 N.

    Args:
        name: object name (prefix of its geoms).
        height: outer height, m (the body origin is at half this height).
        foot_radius: radius of the flat foot, m.
        shoulder_rz: where the flared lower wall meets the steep upper wall: radius and height
            above the bottom, m.
        wall_top_radius: radius of the upper wall's mid-plane at the rim, m.
        rim_radius: outer radius of the flat rim, m.
        wall: wall and rim thickness, m.
        panels: boxes per ring (a multiple of 4).
        mass: total mass, kg.
        grasp_across: take the bowl across its whole rim (both fingers outside, on the rim's
            edges at ±y) instead of by the rim on its +y side; for a bowl narrower than the
            open fingers (:meth:`compact`).
    """

    def __init__(
        self,
        name: str,
        height: float = 0.06,
        foot_radius: float = 0.04,
        shoulder_rz: tuple[float, float] = (0.061, 0.035),
        wall_top_radius: float = 0.064,
        rim_radius: float = 0.085,
        wall: float = 0.004,
        panels: int = 24,
        mass: float = BOWL_MASS,
        rgba: tuple[float, float, float, float] = BOWL_RGBA,
        grasp_across: bool = False,
    ) -> None:
        half_h = height / 2.0
        bottom = -half_h
        rim_thickness = wall + 0.001
        rim_z = half_h - rim_thickness / 2.0
        geoms = _Geoms(rgba, BOWL_FRICTION)
        foot_half = (foot_radius, wall / 2.0 + 0.0005)
        geoms.add(
            "cylinder",
            (0.0, 0.0, bottom + foot_half[1]),
            (1.0, 0.0, 0.0, 0.0),
            foot_half,
            "base",
            math.pi * foot_radius**2 * 2.0 * foot_half[1],
        )
        shoulder_r, shoulder_z = shoulder_rz
        geoms.add_ring(
            "lower",
            (foot_radius, bottom + 2.0 * foot_half[1]),
            (shoulder_r, bottom + shoulder_z),
            wall,
            panels,
        )
        geoms.add_ring(
            "upper", (shoulder_r, bottom + shoulder_z), (wall_top_radius, rim_z), wall, panels
        )
        geoms.add_ring(
            "rim", (wall_top_radius - wall / 2.0, rim_z), (rim_radius, rim_z), rim_thickness, panels
        )
        inner_wall_r = wall_top_radius - wall / 2.0
        self._pad_point: Point3 = (
            (0.0, 0.0, half_h - 0.016)
            if grasp_across
            else (0.0, (inner_wall_r + rim_radius) / 2.0, half_h - 0.012)
        )
        # Down the steep upper wall to 1 mm above its shoulder: the fingers inside reach the
        # flared lower wall, which overhangs them.
        self._deep_pad_point: Point3 = (
            self._pad_point
            if grasp_across
            else (self._pad_point[0], self._pad_point[1], bottom + shoulder_z + 0.001)
        )
        self._grasp_width = 2.0 * rim_radius if grasp_across else rim_radius - inner_wall_r
        self._rest_height = half_h
        self._footprint = rim_radius
        super().__init__(
            name=name,
            total_size=[rim_radius, rim_radius, half_h],
            **geoms.composite_args(mass),
        )

    @classmethod
    def compact(cls, name: str, rim_radius: float) -> BowlObject:
        """A small bowl (a dip bowl) of outer radius ``rim_radius`` (m, at most the open
        fingers' half span), 2.5 cm tall on a wide foot (it stands when a finger brushes it),
        3 mm walls, its mass scaled with its surface, taken across the whole rim."""
        k = rim_radius / 0.085
        return cls(
            name,
            height=0.025,
            foot_radius=0.6 * rim_radius,
            shoulder_rz=(0.8 * rim_radius, 0.012),
            wall_top_radius=0.85 * rim_radius,
            rim_radius=rim_radius,
            wall=0.003,
            mass=BOWL_MASS * k * k,
            grasp_across=True,
        )

    @property
    def rest_height_m(self) -> float:
        return self._rest_height

    @property
    def pad_point_obj(self) -> Point3:
        """On the rim's +y side, halfway between the inner wall and the rim's edge, the pads'
        lower edges 1.2 cm below the rim top (they cover the top 1.2 cm of the wall and the
        whole rim edge); taken across, over the centre, 1.6 cm below the rim top (the pads
        cover the rim's edges and the top of the outer wall)."""
        return self._pad_point

    @property
    def deep_pad_point_obj(self) -> Point3:
        """Taken by the rim, the pad point lowered to 1 mm above the shoulder (2.4 cm below
        the rim top for the default bowl): a hinged finger inside the bowl then curls onto the
        flared lower wall, which rests on its tip, and the one outside presses the rim's
        edge near its knuckle; taken across, the pad point."""
        return self._deep_pad_point

    @property
    def grasp_width_m(self) -> float:
        return self._grasp_width

    @property
    def footprint_radius_m(self) -> float:
        return self._footprint


class SpoonObject(CompositeObject):
    """A serving spoon lying face up along the x axis, head at +x: an ellipsoid head resting on
    the table and a flat handle that rises from the table at its end to the neck.

    The gripper takes it by the handle at its centre of mass (5 mm behind the neck, where the
    handle is about 1.7 cm above the table): the fingers close across the handle's width, and
    the spoon's weight makes no moment about the pinch (a grasp 3 cm farther back let it pivot
    head down out of the JACO hand's fingertip pinch).

    Args:
        name: object name.
        head_half_sizes: ellipsoid half sizes of the head (x, y, z), m.
        handle_length: length of the handle, m.
        handle_width: width of the handle (along y), m.
        handle_thickness: thickness of the handle, m.
        neck_height: height of the handle's mid-plane above the table where it joins the head,
            m.
        grasp_from_neck: distance along the handle from the neck to the grasp point, m;
            ``None``: below the centre of mass (at least 5 mm behind the neck).
        mass: total mass, kg.
    """

    def __init__(
        self,
        name: str,
        head_half_sizes: Point3 = (0.03, 0.021, 0.007),
        handle_length: float = 0.14,
        handle_width: float = 0.02,
        handle_thickness: float = 0.003,
        neck_height: float = 0.018,
        grasp_from_neck: float | None = None,
        mass: float = SPOON_MASS,
        rgba: tuple[float, float, float, float] = SPOON_RGBA,
    ) -> None:
        hx, hy, hz = head_half_sizes
        half_t = handle_thickness / 2.0
        # Coordinates first relative to the head centre's footprint on the table (z = 0 on the
        # table); the handle end's bottom edge rests on the table.
        neck = (-hx + 0.005, neck_height)
        slope = math.asin((neck_height - half_t) / handle_length)  # first guess: cos = 1
        slope = math.asin((neck_height - half_t * math.cos(slope)) / handle_length)
        end = (neck[0] - handle_length * math.cos(slope), neck[1] - handle_length * math.sin(slope))
        top = max(2.0 * hz, neck_height + half_t)
        origin = ((end[0] + hx) / 2.0, top / 2.0)  # bounding-box centre
        geoms = _Geoms(rgba, SPOON_FRICTION)
        geoms.add(
            "ellipsoid",
            (-origin[0], 0.0, hz - origin[1]),
            (1.0, 0.0, 0.0, 0.0),
            head_half_sizes,
            "head",
            4.0 / 3.0 * math.pi * hx * hy * hz,
        )
        handle_half = (handle_length / 2.0, handle_width / 2.0, half_t)
        geoms.add(
            "box",
            ((neck[0] + end[0]) / 2.0 - origin[0], 0.0, (neck[1] + end[1]) / 2.0 - origin[1]),
            # rotate about y by -slope: the handle's x axis rises toward the head
            (math.cos(slope / 2.0), 0.0, -math.sin(slope / 2.0), 0.0),
            handle_half,
            "handle",
            _box_volume(handle_half),
        )
        if grasp_from_neck is None:
            centre_x = (  # the centre of mass along x: head and handle of one density
                geoms.volume_m3 - _box_volume(handle_half)
            ) * -origin[0] + _box_volume(handle_half) * ((neck[0] + end[0]) / 2.0 - origin[0])
            centre_x = centre_x / geoms.volume_m3 + origin[0]
            grasp_from_neck = max(0.005, (neck[0] - centre_x) / math.cos(slope))
        grasp_x = neck[0] - grasp_from_neck * math.cos(slope)
        grasp_z = neck[1] - grasp_from_neck * math.sin(slope)
        # The pads' lower edge 1.5 mm below the handle's edge.
        self._pad_point: Point3 = (grasp_x - origin[0], 0.0, grasp_z - 0.004 - origin[1])
        self._grasp_width = handle_width
        self._rest_height = origin[1]
        half_length, half_width = (hx - end[0]) / 2.0, max(hy, handle_width / 2.0)
        self._footprint = math.hypot(half_length, half_width)
        super().__init__(
            name=name,
            total_size=[(hx - end[0]) / 2.0, max(hy, handle_width / 2.0), top / 2.0],
            **geoms.composite_args(mass),
        )

    @property
    def rest_height_m(self) -> float:
        return self._rest_height

    @classmethod
    def compact(cls, name: str, footprint_radius: float) -> SpoonObject:
        """A small spoon (a salt spoon) that fits a footprint of ``footprint_radius`` m: head
        2 cm long and 1.6 cm wide, a handle as wide rising to a 1.2 cm high neck, taken just
        behind the neck; 10 g."""
        head = (0.01, 0.008, 0.005)
        handle_width = 0.016
        half_length = math.sqrt(footprint_radius**2 - (handle_width / 2.0) ** 2)
        return cls(
            name,
            head_half_sizes=head,
            handle_length=2.0 * half_length - 2.0 * head[0] + 0.005,
            handle_width=handle_width,
            neck_height=0.012,
            grasp_from_neck=0.006,
            mass=0.01,
        )

    @property
    def pad_point_obj(self) -> Point3:
        """Under the handle's centre line, ``grasp_from_neck`` behind the neck (at the centre of
        mass), m."""
        return self._pad_point

    @property
    def deep_pad_point_obj(self) -> Point3:
        """The pad point: nothing on it allows a deeper grasp."""
        return self.pad_point_obj

    @property
    def grasp_width_m(self) -> float:
        return self._grasp_width

    @property
    def footprint_radius_m(self) -> float:
        return self._footprint


class LemonObject(MujocoXMLObject):
    """robosuite's lemon model (``objects/lemon.xml``), scaled to a real lemon (8.1 cm long,
    4.8 cm across), lying along x, with a real lemon's mass and peel friction.

    Args:
        name: object name.
        scale: scale of robosuite's model (6.75 × 4.0 × 4.0 cm).
        mass: mass, kg.
    """

    #: Half height of robosuite's unscaled lemon, m (its mesh spans ±0.02 m in z).
    _HALF_HEIGHT = 0.02
    #: Half length of robosuite's unscaled lemon, m (along x).
    HALF_LENGTH = 0.03375

    def __init__(self, name: str, scale: float = 1.2, mass: float = LEMON_MASS) -> None:
        super().__init__(
            xml_path_completion("objects/lemon.xml"),
            name=name,
            joints="default",
            obj_type="all",
            duplicate_collision_geoms=True,
            scale=scale,
        )
        for geom in self.get_obj().iter("geom"):
            if geom.get("group") == "0":  # the collision geom (the visual copy is group 1)
                geom.attrib.pop("density", None)
                geom.set("mass", str(mass))
                geom.set("friction", " ".join(str(f) for f in LEMON_FRICTION))
        self._rest_height = self._HALF_HEIGHT * scale
        self._footprint = self.HALF_LENGTH * scale
        self._grasp_width = 2.0 * self._HALF_HEIGHT * scale  # round across its long axis

    @classmethod
    def compact(cls, name: str, footprint_radius: float) -> LemonObject:
        """The lemon scaled down to ``footprint_radius`` m of half length (a lime, a kumquat),
        its mass with its volume."""
        scale = footprint_radius / cls.HALF_LENGTH
        return cls(name, scale=scale, mass=LEMON_MASS * (scale / 1.2) ** 3)

    @property
    def footprint_radius_m(self) -> float:
        return self._footprint

    @property
    def rest_height_m(self) -> float:
        return self._rest_height

    @property
    def pad_point_obj(self) -> Point3:
        """The pads' lower edges 8 mm below the lemon's centre: they close on its widest part,
        the Rethink palm stays clear of its top."""
        return (0.0, 0.0, -0.008)

    @property
    def deep_pad_point_obj(self) -> Point3:
        """The pad point: nothing on it allows a deeper grasp."""
        return self.pad_point_obj

    @property
    def grasp_width_m(self) -> float:
        return self._grasp_width


class MarkerObject(BoxObject):
    """A 4 cm grey cube for scene objects without a model, grasped across its middle."""

    def __init__(self, name: str, half_size: float = 0.02) -> None:
        super().__init__(
            name=name,
            size=[half_size] * 3,
            rgba=list(MARKER_RGBA),
            friction=list(BOWL_FRICTION),
            density=500.0,
            rng=None,
        )
        self._rest_height = half_size
        self._footprint = math.sqrt(2.0) * half_size
        self._grasp_width = 2.0 * half_size

    @classmethod
    def compact(cls, name: str, footprint_radius: float) -> MarkerObject:
        """A smaller cube whose footprint fits ``footprint_radius`` m."""
        return cls(name, half_size=footprint_radius / math.sqrt(2.0))

    @property
    def footprint_radius_m(self) -> float:
        return self._footprint

    @property
    def rest_height_m(self) -> float:
        return self._rest_height

    @property
    def pad_point_obj(self) -> Point3:
        """The pads' lower edges 1 cm below the cube's centre."""
        return (0.0, 0.0, -0.01)

    @property
    def deep_pad_point_obj(self) -> Point3:
        """The pad point: nothing on it allows a deeper grasp."""
        return self.pad_point_obj

    @property
    def grasp_width_m(self) -> float:
        return self._grasp_width
