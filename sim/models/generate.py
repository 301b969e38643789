"""Writes the cell's SDF models into this folder: `python -m sim.models.generate [--check]`.

The models are primitive-geometry stand-ins, since no arm or gripper ships offline with Drake:

* `arm.sdf`: 7 revolute joints (axes z-y-z-y-z-y-z, iiwa7-like offsets, limits and efforts), no
  collision geometry on the links; frame `tool_flange` at the end of link7.
* `gripper.sdf`: palm plus two prismatic fingers (0-55 mm each, 40 N effort: a force-limited
  squeeze like a WSG-50) and `grasp_frame` between the fingertips (z = approach direction,
  fingers move along ±y).
* `table.sdf`: a static table whose top surface is the plane z = 0, and a floor below it.
* `box_<edge>mm.sdf`: cubes; the scene sets the mass at run time.

Contact is compliant hydroelastic (with point contact as the fallback), moduli and friction as
measured in the shared Drake notes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sim.models import MODELS_DIR

FINGER_TRAVEL = 0.055  # m per finger, centreline to inner face
FINGER_LENGTH = 0.06
FINGER_EFFORT = 40.0  # N: the squeeze force limit
PALM_HEIGHT = 0.04
# The grasp frame sits 2 cm above the fingertips, so a box gripped at its centre clears the table.
GRASP_Z = PALM_HEIGHT + FINGER_LENGTH - 0.02
TABLE_TOP = (1.2, 1.4, 0.1)  # size; the top surface is z = 0
TABLE_CENTER_XY = (0.3, 0.0)
BOX_EDGES_MM = {40: "0.85 0.15 0.15 1", 50: "0.15 0.7 0.2 1", 60: "0.15 0.3 0.85 1"}

# (offset along the parent's z, axis, lower, upper, effort, link length, radius, mass)
ARM_JOINTS = [
    (0.15, "0 0 1", -2.96, 2.96, 176, 0.19, 0.065, 3.0),
    (0.19, "0 1 0", -2.09, 2.09, 176, 0.21, 0.060, 3.0),
    (0.21, "0 0 1", -2.96, 2.96, 110, 0.19, 0.055, 2.5),
    (0.19, "0 1 0", -2.09, 2.09, 110, 0.21, 0.055, 2.5),
    (0.21, "0 0 1", -2.96, 2.96, 110, 0.19, 0.050, 2.0),
    (0.19, "0 1 0", -2.09, 2.09, 40, 0.081, 0.045, 1.5),
    (0.081, "0 0 1", -3.05, 3.05, 40, 0.045, 0.040, 0.5),
]


def _hydro(mu: float, modulus: float) -> str:
    return (
        "<drake:proximity_properties><drake:compliant_hydroelastic/>"
        f"<drake:hydroelastic_modulus>{modulus:g}</drake:hydroelastic_modulus>"
        "<drake:mesh_resolution_hint>0.01</drake:mesh_resolution_hint>"
        "<drake:hunt_crossley_dissipation>1.0</drake:hunt_crossley_dissipation>"
        f"<drake:mu_dynamic>{mu:g}</drake:mu_dynamic><drake:mu_static>{mu:g}</drake:mu_static>"
        "</drake:proximity_properties>"
    )


def _inertial(mass: float, ixx: float, iyy: float, izz: float, pose: str = "0 0 0 0 0 0") -> str:
    return (
        f"<inertial><pose>{pose}</pose><mass>{mass:g}</mass><inertia><ixx>{ixx:.6g}</ixx>"
        f"<iyy>{iyy:.6g}</iyy><izz>{izz:.6g}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz>"
        "</inertia></inertial>"
    )


def _box_inertial(mass: float, sx: float, sy: float, sz: float, pose: str = "0 0 0 0 0 0") -> str:
    m12 = mass / 12.0
    return _inertial(
        mass, m12 * (sy**2 + sz**2), m12 * (sx**2 + sz**2), m12 * (sx**2 + sy**2), pose
    )


def _box(
    name: str, size: tuple[float, float, float], pose: str, color: str, props: str = ""
) -> str:
    geometry = f"<geometry><box><size>{size[0]:g} {size[1]:g} {size[2]:g}</size></box></geometry>"
    visual = (
        f'<visual name="{name}"><pose>{pose}</pose>{geometry}'
        f"<material><diffuse>{color}</diffuse></material></visual>"
    )
    if not props:
        return visual
    return visual + f'<collision name="{name}"><pose>{pose}</pose>{geometry}{props}</collision>'


def _sdf(model: str, body: str, static: bool = False) -> str:
    static_tag = "<static>true</static>" if static else ""
    return (
        '<?xml version="1.0"?>\n<sdf version="1.9" xmlns:drake="http://drake.mit.edu">\n'
        f'<model name="{model}">{static_tag}\n{body}\n</model>\n</sdf>\n'
    )


def arm_sdf() -> str:
    """The 7-joint arm; link0 is its base (welded to the world by the scene builder)."""
    parts = [
        '<link name="link0">'
        + _inertial(4.0, 0.0124, 0.0124, 0.0098, "0 0 0.075 0 0 0")
        + '<visual name="v"><pose>0 0 0.075 0 0 0</pose><geometry><cylinder><radius>0.07'
        "</radius><length>0.15</length></cylinder></geometry>"
        "<material><diffuse>0.3 0.3 0.3 1</diffuse></material></visual></link>"
    ]
    for i, (offset, axis, lower, upper, effort, length, radius, mass) in enumerate(ARM_JOINTS, 1):
        ixx = mass * (3 * radius**2 + length**2) / 12.0
        color = "1 0.5 0 1" if i % 2 else "0.9 0.9 0.9 1"
        parts.append(
            f'<link name="link{i}"><pose relative_to="joint{i}"/>'
            + _inertial(mass, ixx, ixx, mass * radius**2 / 2, f"0 0 {length / 2:g} 0 0 0")
            + f'<visual name="v"><pose>0 0 {length / 2:g} 0 0 0</pose><geometry><cylinder>'
            f"<radius>{radius:g}</radius><length>{length:g}</length></cylinder></geometry>"
            f"<material><diffuse>{color}</diffuse></material></visual></link>"
        )
        parts.append(
            f'<joint name="joint{i}" type="revolute"><parent>link{i - 1}</parent>'
            f'<child>link{i}</child><pose relative_to="link{i - 1}">0 0 {offset:g} 0 0 0</pose>'
            f"<axis><xyz>{axis}</xyz><limit><lower>{lower:g}</lower><upper>{upper:g}</upper>"
            f"<effort>{effort:g}</effort><velocity>1.5</velocity></limit>"
            "<dynamics><damping>0.5</damping></dynamics></axis></joint>"
        )
    parts.append(
        '<frame name="tool_flange" attached_to="link7"><pose>0 0 0.045 0 0 0</pose></frame>'
    )
    return _sdf("arm", "\n".join(parts))


def gripper_sdf() -> str:
    """The parallel gripper; its `body` frame is welded to the arm's tool flange."""
    palm = (0.05, 0.14, PALM_HEIGHT)
    parts = [
        '<link name="body">'
        + _box_inertial(0.5, *palm, f"0 0 {PALM_HEIGHT / 2:g} 0 0 0")
        + _box("palm", palm, f"0 0 {PALM_HEIGHT / 2:g} 0 0 0", "0.2 0.2 0.8 1", _hydro(0.5, 1e7))
        + "</link>",
        f'<frame name="grasp_frame" attached_to="body"><pose>0 0 {GRASP_Z:g} 0 0 0</pose></frame>',
    ]
    finger = (0.02, 0.012, FINGER_LENGTH)
    for side, sign in (("left", 1), ("right", -1)):
        pose = f"0 {sign * finger[1] / 2:g} {FINGER_LENGTH / 2:g} 0 0 0"
        parts.append(
            f'<link name="finger_{side}"><pose relative_to="finger_{side}_joint"/>'
            + _box_inertial(0.05, *finger, pose)
            + _box("finger", finger, pose, "0.1 0.1 0.1 1", _hydro(1.0, 1e6))
            + "</link>"
        )
        parts.append(
            f'<joint name="finger_{side}_joint" type="prismatic"><parent>body</parent>'
            f'<child>finger_{side}</child><pose relative_to="body">0 0 {PALM_HEIGHT:g} 0 0 0</pose>'
            f"<axis><xyz>0 {sign} 0</xyz><limit><lower>0</lower><upper>{FINGER_TRAVEL:g}</upper>"
            f"<effort>{FINGER_EFFORT:g}</effort><velocity>0.2</velocity></limit>"
            "<dynamics><damping>2.0</damping></dynamics></axis></joint>"
        )
    return _sdf("gripper", "\n".join(parts))


def table_sdf() -> str:
    """A static table with its top surface at z = 0 (legs are visual only) and a floor."""
    sx, sy, sz = TABLE_TOP
    cx, cy = TABLE_CENTER_XY
    wood, props = "0.6 0.45 0.3 1", _hydro(0.5, 1e7)
    parts = [f'<link name="top"><pose>{cx:g} {cy:g} {-sz / 2:g} 0 0 0</pose>']
    parts.append(_box("top", TABLE_TOP, "0 0 0 0 0 0", wood, props))
    leg_z = -(0.75 - sz) / 2 - sz / 2
    for i, (lx, ly) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)]):
        pose = f"{lx * (sx / 2 - 0.05):g} {ly * (sy / 2 - 0.05):g} {leg_z:g} 0 0 0"
        parts.append(_box(f"leg{i}", (0.05, 0.05, 0.75 - sz), pose, wood))
    parts.append("</link>")
    parts.append('<link name="floor"><pose>0.3 0 -0.8 0 0 0</pose>')
    parts.append(_box("floor", (4.0, 4.0, 0.1), "0 0 0 0 0 0", "0.5 0.5 0.5 1", props))
    parts.append("</link>")
    return _sdf("table", "\n".join(parts), static=True)


def box_sdf(edge_mm: int, color: str) -> str:
    """A cube of `edge_mm`; its 0.2 kg default mass is replaced by the scene's."""
    s = edge_mm / 1000.0
    body = (
        '<link name="body">'
        + _box_inertial(0.2, s, s, s)
        + _box("box", (s, s, s), "0 0 0 0 0 0", color, _hydro(1.0, 1e6))
        + "</link>"
    )
    return _sdf(f"box_{edge_mm}mm", body)


def models() -> dict[str, str]:
    """Every model file's name and text."""
    out = {"arm.sdf": arm_sdf(), "gripper.sdf": gripper_sdf(), "table.sdf": table_sdf()}
    for edge_mm, color in BOX_EDGES_MM.items():
        out[f"box_{edge_mm}mm.sdf"] = box_sdf(edge_mm, color)
    return out


def write(folder: Path = MODELS_DIR) -> None:
    for name, text in models().items():
        (folder / name).write_text(text)


def stale(folder: Path = MODELS_DIR) -> list[str]:
    """Model files whose committed text differs from what this module writes."""
    return [
        name
        for name, text in models().items()
        if not (folder / name).exists() or (folder / name).read_text() != text
    ]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--check", action="store_true", help="fail if a model file is stale")
    if parser.parse_args().check:
        names = stale()
        for name in names:
            print(f"stale model: sim/models/{name}", file=sys.stderr)
        return 1 if names else 0
    write()
    return 0


if __name__ == "__main__":
    sys.exit(main())
