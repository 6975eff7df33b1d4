"""The robot's sensors in its MJCF (issue 31): the encoders, the trunk IMU and a 6-axis force/torque
sensor at each ankle, as MuJoCo <sensor> elements. Sensors are passive: MuJoCo computes them beside
the dynamics, which they do not change.

Both exports call :func:`add_sensors`; what differs between them is the feet they pass, a label per
foot body (the floating export's ``{"left": "left_foot", "right": "right_foot"}``, the stance-rooted
export's ``{"stance": "foot", "swing": "swing_foot"}``), so the one naming covers both:

- ``{joint}_pos``: a ``jointpos`` sensor per motor joint (the encoders: every ``<motor>``'s joint);
- ``imu_quat``, ``imu_gyro``: ``framequat`` and ``gyro`` at the trunk site (the IMU);
- ``{L}_force``, ``{L}_torque``: ``force`` and ``torque`` at the site ``{L}_ankle``, at the foot body's
  frame (both exports put it at the ankle). MuJoCo's force sensor measures the interaction between
  the site's body and its parent, so the site is on the foot where the foot hangs from the leg and,
  where the foot is the tree's root (the stance-rooted export's stance foot, hung from the world),
  on the leg's first body at the same point: :func:`ankle_sites` says which, and the reading's sign
  and frame follow from it (runtime/mujoco/sensors.py)."""
from __future__ import annotations

import xml.etree.ElementTree as ET

from .floating_map import ROOT

TRUNK_SITE = "trunk"
IMU = ("imu_quat", "imu_gyro")


def encoder(joint):
    return f"{joint}_pos"


def ankle_site(label):
    return f"{label}_ankle"


def foot_sensors(label):
    """(force sensor, torque sensor) of the foot labelled ``label``."""
    return f"{label}_force", f"{label}_torque"


def ankle_sites(root, feet):
    """{label: the body the ankle site of foot ``feet[label]`` is on}: the foot body itself where it
    has a parent body, else (a root foot, hung from the world) its first child body, the leg's."""
    bodies = {b.get("name"): b for b in root.iter("body")}
    world = root.find("worldbody")
    carriers = {}
    for label, foot in feet.items():
        if foot not in bodies:
            raise ValueError(f"add_sensors: no foot body {foot!r} in the MJCF")
        body = bodies[foot]
        if body in list(world):  # hung from the world: the ankle's force is the leg's on the foot
            leg = body.find("body")
            if leg is None:
                raise ValueError(f"add_sensors: the foot {foot!r} is the tree's root and carries no leg")
            body = leg
        carriers[label] = body
    return carriers


def add_sensors(root, feet, trunk_site=TRUNK_SITE):
    """Add the sensors of the module's docstring to the MJCF element ``root`` (in place): encoders of
    every motor joint, the IMU at ``trunk_site`` and a force/torque sensor at each foot of ``feet``
    ({label: foot body name}). Returns ``root``."""
    sensor = ET.SubElement(root, "sensor")
    for motor in root.findall("actuator/motor"):
        ET.SubElement(sensor, "jointpos", name=encoder(motor.get("joint")), joint=motor.get("joint"))
    quat, gyro = IMU
    ET.SubElement(sensor, "framequat", name=quat, objtype="site", objname=trunk_site)
    ET.SubElement(sensor, "gyro", name=gyro, site=trunk_site)
    for label, body in ankle_sites(root, feet).items():
        # at the ankle, the foot body's frame: the leg's first body starts there too (pos 0)
        ET.SubElement(body, "site", name=ankle_site(label), pos="0 0 0", size="0.002")
        force, torque = foot_sensors(label)
        ET.SubElement(sensor, "force", name=force, site=ankle_site(label))
        ET.SubElement(sensor, "torque", name=torque, site=ankle_site(label))
    return root


def sensor_roles(roles, legs):
    """The floating layout's sensor roles (what :func:`add_sensors` names on the floating export, and
    what a user's file maps by role: runtime/mujoco/attach.py) of its joint ``roles`` (the root's
    first) and ``legs``: an encoder per leg joint, the IMU, each ankle's 6-axis force/torque sensor."""
    return ([f"{r}_pos" for r in roles[len(ROOT):]] + ["imu_quat", "imu_gyro"]
            + [f"{side}_{kind}" for side in legs for kind in ("force", "torque")])
