"""Scene objects from robosuite's object library and from a user's MJCF or mesh file.

:class:`ModelObject` wraps a robosuite-format object model (robosuite's own ``objects/*.xml``, or
one this module writes around a user's mesh or MJCF body) as a free body with a scale and a mass,
and measures from the compiled model what the scene and the grasp need: how high its body origin
rests above the table, its footprint, and where the finger pads close on it — across its middle
(the centre of its collision geoms' bounding box in x and y), their lower edges
``grasp_height_m`` above its bottom (by default a quarter of its height, 0.5–4 cm).

Mistakes (a file that does not exist or does not load, a model without collision geoms) raise
:class:`~sapomdp.errors.UserError` with one line naming the object and the file.

All lengths in m (object frame: the body origin, the model's axes), masses in kg. This module
imports robosuite at import time; import it only through :mod:`sapomdp.robot.table_env`.
"""

from __future__ import annotations

import copy
import math
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.config import ObjectModel
from sapomdp.errors import UserError
from sapomdp.robot.robosuite_runtime import import_robosuite

import_robosuite()

import mujoco  # noqa: E402
from robosuite.models.objects import MujocoXMLObject  # noqa: E402
from robosuite.utils.mjcf_utils import xml_path_completion  # noqa: E402

#: robosuite's object library: model → its file under robosuite's assets.
LIBRARY_FILES = {
    ObjectModel.BREAD: "objects/bread.xml",
    ObjectModel.CAN: "objects/can.xml",
    ObjectModel.MILK: "objects/milk.xml",
    ObjectModel.CEREAL: "objects/cereal.xml",
    ObjectModel.BOTTLE: "objects/bottle.xml",
}
#: Contact friction (sliding, torsional m, rolling m) of a user's object: a dry rigid surface.
FILE_FRICTION = (1.0, 0.005, 0.0001)
#: Mass of a user's object when none is given, kg (water-like density is unknown for meshes).
FILE_DEFAULT_MASS = 0.1
#: The default grasp height: this share of the object's height, within these bounds, m.
_GRASP_HEIGHT_SHARE, _GRASP_HEIGHT_MIN, _GRASP_HEIGHT_MAX = 0.25, 0.005, 0.04


def _collision_extent(model: Any, body: int) -> tuple[np.ndarray, np.ndarray]:
    """The bounding box (low, high corners, body frame, m) of the collision geoms (group 0) of
    ``body`` in a compiled ``mujoco.MjModel``."""
    corners = []
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    for g in range(model.ngeom):
        if int(model.geom_bodyid[g]) != body or int(model.geom_group[g]) != 0:
            continue
        centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, model.geom_quat[g])
        local = signs * half + centre
        corners.append(local @ rot.reshape(3, 3).T + model.geom_pos[g])
    if not corners:
        raise ValueError("no collision geoms")
    points = np.concatenate(corners)
    return points.min(axis=0), points.max(axis=0)


class ModelObject(MujocoXMLObject):
    """A robosuite-format object model as a free scene object.

    Args:
        name: object name.
        xml_path: the robosuite-format MJCF (``<body name="object">`` inside a body with
            ``bottom_site``, ``top_site`` and ``horizontal_radius_site``).
        scale: uniform scale.
        mass: total mass, kg; ``0`` keeps the model's own (its geoms' densities).
        grasp_height: height of the pads' lower edges above the object's bottom, m; ``0`` = a
            quarter of its height, 0.5–4 cm.
        what: how to name the model in error messages.

    Raises:
        UserError: the model does not compile or has no collision geoms.
    """

    def __init__(
        self,
        name: str,
        xml_path: str,
        scale: float = 1.0,
        mass: float = 0.0,
        grasp_height: float = 0.0,
        what: str = "",
    ) -> None:
        super().__init__(
            xml_path,
            name=name,
            joints="default",
            obj_type="all",
            duplicate_collision_geoms=True,
            scale=scale if scale != 1.0 else None,
        )
        what = what or xml_path
        try:
            compiled = self._compile_without_joints()
            body = mujoco.mj_name2id(compiled, mujoco.mjtObj.mjOBJ_BODY, self.root_body)
            low, high = _collision_extent(compiled, body)
        except ValueError as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise UserError(f"scene object {name!r}: {what} does not load ({first})") from None
        if mass > 0.0:
            self._set_mass(mass, float(compiled.body_mass[body]))
        height = float(high[2] - low[2])
        default = min(max(_GRASP_HEIGHT_SHARE * height, _GRASP_HEIGHT_MIN), _GRASP_HEIGHT_MAX)
        lift_from_bottom = grasp_height if grasp_height > 0.0 else default
        centre = (low + high) / 2.0
        self._rest_height = -float(low[2])
        self._pad_point = (float(centre[0]), float(centre[1]), float(low[2]) + lift_from_bottom)
        corners_xy = [(x, y) for x in (low[0], high[0]) for y in (low[1], high[1])]
        self._footprint = max(math.hypot(x, y) for x, y in corners_xy)
        self._grasp_width = float(high[1] - low[1])
        self._height = height

    def _compile_without_joints(self) -> Any:
        """The model on its own as a ``mujoco.MjModel`` (its free joint, nested in robosuite's
        wrapper body, would not compile)."""
        root = copy.deepcopy(self.root)
        for parent in root.iter():
            for joint in [c for c in parent if c.tag in ("joint", "freejoint")]:
                parent.remove(joint)
        return mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))

    def _set_mass(self, mass: float, model_mass: float) -> None:
        """Scale the collision geoms' densities (or masses) so the body weighs ``mass`` kg."""
        factor = mass / model_mass
        for geom in self.get_obj().iter("geom"):
            if geom.get("group") != "0":
                continue
            if geom.get("mass") is not None:
                geom.set("mass", str(float(geom.get("mass", "0")) * factor))
            else:
                geom.set("density", str(float(geom.get("density", "1000")) * factor))

    @property
    def rest_height_m(self) -> float:
        return self._rest_height

    @property
    def pad_point_obj(self) -> tuple[float, float, float]:
        """Over the middle of the bounding box, at the grasp height above the bottom."""
        return self._pad_point

    @property
    def deep_pad_point_obj(self) -> tuple[float, float, float]:
        """The pad point: a model's bounding box says nothing of a deeper grasp."""
        return self._pad_point

    @property
    def footprint_radius_m(self) -> float:
        return self._footprint

    @property
    def grasp_width_m(self) -> float:
        """The bounding box's extent along y (the fingers close along y), m."""
        return self._grasp_width

    @property
    def height_m(self) -> float:
        return self._height


def library_object(
    name: str, model: ObjectModel, scale: float, mass: float, grasp_height: float
) -> ModelObject:
    """One of robosuite's library objects (:data:`LIBRARY_FILES`)."""
    return ModelObject(
        name,
        xml_path_completion(LIBRARY_FILES[model]),
        scale=scale,
        mass=mass,
        grasp_height=grasp_height,
        what=f"robosuite's {model.value} model",
    )


def _wrapper_xml(name: str, asset: list[ET.Element], body_children: list[ET.Element]) -> str:
    """A robosuite-format object MJCF around ``body_children`` (the sites are not used: the
    geometry is measured from the compiled model)."""
    root = ET.Element("mujoco", model=name)
    assets = ET.SubElement(root, "asset")
    assets.extend(asset)
    outer = ET.SubElement(ET.SubElement(root, "worldbody"), "body")
    inner = ET.SubElement(outer, "body", name="object")
    inner.extend(body_children)
    for site in ("bottom_site", "top_site", "horizontal_radius_site"):
        ET.SubElement(outer, "site", name=site, pos="0 0 0", size="0.001", rgba="0 0 0 0")
    return ET.tostring(root, encoding="unicode")


def _mesh_parts(name: str, path: Path) -> tuple[list[ET.Element], list[ET.Element]]:
    """Asset and geoms of an object made of one mesh file, its collision geom's friction and
    contact those of :data:`FILE_FRICTION`."""
    mesh = ET.Element("mesh", name=f"{name}_mesh", file=str(path.resolve()))
    geom = ET.Element(
        "geom",
        type="mesh",
        mesh=f"{name}_mesh",
        group="0",
        condim="4",
        friction=" ".join(str(f) for f in FILE_FRICTION),
        rgba="0.8 0.6 0.4 1",
    )
    return [mesh], [geom]


def _mjcf_parts(name: str, path: Path) -> tuple[list[ET.Element], list[ET.Element]]:
    """Asset and body contents of a user's MJCF: its ``<asset>`` (file paths made absolute,
    honouring ``<compiler meshdir/texturedir/assetdir>``) and its first ``<worldbody>`` body
    (or the worldbody's geoms), without joints (the scene adds a free joint)."""
    try:
        tree = ET.parse(path)
    except ET.ParseError as exc:
        raise UserError(f"scene object {name!r}: {path} is not valid XML ({exc})") from None
    root = tree.getroot()
    compiler = root.find("compiler")
    base = path.resolve().parent
    dirs = {"mesh": "meshdir", "hfield": "meshdir", "texture": "texturedir", "skin": "meshdir"}
    asset: list[ET.Element] = []
    for node in root.iter("asset"):
        for item in node:
            file = item.get("file")
            if file is not None:
                folder = ""
                if compiler is not None:
                    folder = compiler.get(dirs.get(item.tag, ""), compiler.get("assetdir", ""))
                item.set("file", str((base / folder / file).resolve()))
            asset.append(item)
    worldbody = root.find("worldbody")
    if worldbody is None:
        raise UserError(f"scene object {name!r}: {path} has no <worldbody>")
    body = worldbody.find("body")
    source = body if body is not None else worldbody
    children = [c for c in source if c.tag not in ("joint", "freejoint", "light", "camera")]
    for geom in (c for c in children if c.tag == "geom"):
        geom.set("group", "0")  # the visual copies are made by robosuite
    return asset, children


def file_object(
    name: str, path: Path, scale: float, mass: float, grasp_height: float
) -> ModelObject:
    """An object from a user's mesh (``.obj``, ``.stl``) or MJCF (``.xml``) file; a mesh gets
    :data:`FILE_FRICTION` and, without a mass, :data:`FILE_DEFAULT_MASS`."""
    if not path.is_file():
        raise UserError(f"scene object {name!r}: file {str(path)!r} does not exist")
    is_mesh = path.suffix.lower() in (".obj", ".stl")
    asset, children = _mesh_parts(name, path) if is_mesh else _mjcf_parts(name, path)
    xml = _wrapper_xml(name, asset, children)
    try:
        mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:
        first = str(exc).strip().splitlines()[0]
        raise UserError(f"scene object {name!r}: {path} does not load ({first})") from None
    with tempfile.TemporaryDirectory(prefix="sapomdp-object-") as folder:
        wrapper = Path(folder) / f"{name}.xml"
        wrapper.write_text(xml)
        return ModelObject(
            name,
            str(wrapper),
            scale=scale,
            mass=mass if mass > 0.0 or not is_mesh else FILE_DEFAULT_MASS,
            grasp_height=grasp_height,
            what=str(path),
        )
