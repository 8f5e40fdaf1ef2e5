"""Reads the planning query of a scene file (docs/scene-format.md) without ROS."""
import math

import yaml


class SceneInputError(Exception):
    """Bad scene input; the message is one line naming the file and field."""


def _quaternion_from_rpy_deg(rpy_deg):
    """R = Rz(yaw) Ry(pitch) Rx(roll) as (x, y, z, w)."""
    r, p, y = (math.radians(float(a)) for a in rpy_deg)
    cr, sr = math.cos(r / 2), math.sin(r / 2)
    cp, sp = math.cos(p / 2), math.sin(p / 2)
    cy, sy = math.cos(y / 2), math.sin(y / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def read_query(path):
    """Returns dict(name, start=(xyz, quat), goal=(xyz, quat or None), d_min) from a scene file.

    Only what the runner needs; the full strict check is loadScene() in the planner nodelet.
    """
    try:
        with open(path) as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise SceneInputError("%s: cannot read: %s" % (path, e.strerror))
    except yaml.YAMLError as e:
        raise SceneInputError("%s: invalid YAML: %s" % (path, str(e).splitlines()[0]))
    if not isinstance(data, dict):
        raise SceneInputError("%s: not a mapping" % path)

    def pose(key, rpy_required):
        entry = data.get(key)
        if not isinstance(entry, dict) or "position" not in entry:
            raise SceneInputError("%s: %s: missing 'position'" % (path, key))
        pos = entry["position"]
        if not isinstance(pos, list) or len(pos) != 3:
            raise SceneInputError("%s: %s.position: expected [x, y, z]" % (path, key))
        try:
            xyz = tuple(float(v) for v in pos)
        except (TypeError, ValueError):
            raise SceneInputError("%s: %s.position: not numbers" % (path, key))
        rpy = entry.get("rpy_deg")
        if rpy is None:
            quat = (0.0, 0.0, 0.0, 1.0) if rpy_required else None
        else:
            if not isinstance(rpy, list) or len(rpy) != 3:
                raise SceneInputError("%s: %s.rpy_deg: expected [roll, pitch, yaw]" % (path, key))
            quat = _quaternion_from_rpy_deg(rpy)
        return xyz, quat

    if "name" not in data:
        raise SceneInputError("%s: name: missing" % path)
    planner = data.get("planner") or {}
    d_min = float(planner.get("d_min", 0.6)) if isinstance(planner, dict) else 0.6
    return {"name": str(data["name"]), "start": pose("start", True), "goal": pose("goal", False),
            "d_min": d_min}
