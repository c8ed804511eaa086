"""The MJCF (MuJoCo's XML model) of a run's body, built from its ``summary.json`` alone.

SPEC's plane is MuJoCo's x-z plane: SPEC's x is MuJoCo's x, SPEC's y (up) is MuJoCo's z,
and every hinge turns about (0, -1, 0), so that a positive joint angle is counter-clockwise
in SPEC's x-y plane. The world holds a floor (the plane z = 0) and the foot, a free planar
body (``foot_x``, ``foot_z`` slides and the ``foot_pitch`` hinge, all zero with the sole
flat on the floor, the ankle at (0, h0)) whose box sole runs from the heel x = -a0b to the
toe x = a0f. Links 1..5 hang from it, joint ``q<j>`` at O_(j-1) (the ankle for j = 1),
each link's frame along the link (its x axis from O_(j-1) towards O_j at q = 0), its centre
of mass a_j - c_j from the proximal joint (c_j is measured from the distal end), mass m_j
and centroidal inertia I_j about the hinge axis. A ``motor`` on each joint applies u_j
(gear 1, no limits: the controllers clip). Only the floor collides with anything (bodies
have contype 0, conaffinity 1; the floor contype 1, conaffinity 0): the sole, and the
contact geometry, spheres at O1..O5 (``points``) or capsules along the links
(``capsules``). Sensors: ``ankle_force`` / ``ankle_torque`` (the foot's force on the shank,
in the shank's frame at the ankle) and the floor's net contact force on the sole (with its
torque and point) and on each contact geom (world frame). ``lock<j>`` equality constraints
(inactive in the model) hold each joint at the start pose during the settle phase; the
keyframe ``start`` is the start pose with the foot at zero.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tempfile
from pathlib import Path

from getup.io.names import NLINK
from getup.io.records import ConfigError
from getup.model.params import ContactParams, ModelParams
from getup.sim.mujoco.settings import CAPSULE_RADII, MujocoSettings

HINGE_AXIS = "0 -1 0"
"""Counter-clockwise in SPEC's x-y plane is a rotation about MuJoCo's -y."""
FOOT_JOINTS = ("foot_x", "foot_z", "foot_pitch")
"""The foot's degrees of freedom: qpos[0:3] = foot_pose = [x m, z m, pitch rad]."""
JOINTS = tuple(f"q{j}" for j in range(1, NLINK + 1))
"""The body's joints: qpos[3:8] = q."""
BODY_NAMES = ("shank", "thigh", "trunk", "upper_arm", "forearm")
DEFAULT = MujocoSettings()


def _f(v: float) -> str:
    return repr(float(v))


def _v(*vs: float) -> str:
    return " ".join(_f(v) for v in vs)


def model_from_summary(summary: dict) -> tuple[ModelParams, ContactParams, tuple[float, ...]]:
    """The body, the law and the start pose of a run's ``summary.json``, validated.

    Parameters
    ----------
    summary : dict
        A run's summary (``model``, ``contact``, ``q_start``).

    Returns
    -------
    model : ModelParams
    contact : ContactParams
    q_start : tuple of 5 floats
        rad.

    Raises
    ------
    ConfigError
        A missing entry or a value out of range (``field`` names it).
    """
    from getup.io.records import build

    for key in ("model", "contact", "q_start"):
        if key not in summary:
            raise ConfigError(f"summary.json has no {key}, which the MJCF needs", field=key)
    model = build(ModelParams, dict(summary["model"]), prefix="model.")
    contact = build(ContactParams, dict(summary["contact"]), prefix="contact.")
    q = summary["q_start"]
    if not isinstance(q, list | tuple) or len(q) != NLINK or not all(
            isinstance(v, int | float) and math.isfinite(v) for v in q):
        raise ConfigError(f"q_start: {q!r} is not five angles in rad", field="q_start")
    return model, contact, tuple(float(v) for v in q)


def _inertia_ok(model: ModelParams) -> None:
    for i in range(NLINK):
        if not model.I[i] > 0:
            raise ConfigError(f"model.I[{i}]: {model.I[i]:g} kg m^2: MuJoCo needs a positive "
                              f"inertia for a moving body")


def _link_geoms(model: ModelParams, i: int, s: MujocoSettings, friction: str) -> list[str]:
    a = model.a[i]
    common = f'contype="0" conaffinity="1" friction="{friction}" group="1"'
    if s.geometry == "points":
        return [f'<geom name="point{i + 1}" type="sphere" size="{_f(s.point_radius)}" '
                f'pos="{_v(a, 0, 0)}" mass="0" {common}/>']
    return [f'<geom name="link{i + 1}" type="capsule" size="{_f(CAPSULE_RADII[i])}" '
            f'fromto="{_v(0, 0, 0, a, 0, 0)}" mass="0" {common}/>']


def build_mjcf(model: ModelParams, contact: ContactParams, q_start: tuple[float, ...],
               settings: MujocoSettings = DEFAULT) -> str:
    """The MJCF text of the body (module docstring).

    Parameters
    ----------
    model : ModelParams
        a, c, m, I, h0, a0f, a0b, g (SI units).
    contact : ContactParams
        Its ``mu`` is every geom's sliding friction (MuJoCo's own law replaces the rest).
    q_start : tuple of 5 floats
        The start pose, rad (the locks' targets and the ``start`` keyframe).
    settings : MujocoSettings

    Returns
    -------
    str
        The MJCF.

    Raises
    ------
    ConfigError
        A body MuJoCo cannot take (a link with no inertia).
    """
    _inertia_ok(model)
    fr = f"{_f(contact.mu)} 0.005 0.0001"
    lines = [*_head(model, settings, fr), *_links(model, settings, fr), '  </worldbody>',
             *_controls(q_start, settings), '</mujoco>', '']
    return "\n".join(lines)


def _head(model: ModelParams, s: MujocoSettings, fr: str) -> list[str]:
    """The MJCF from ``<mujoco>`` to the foot's body (its sliding joints, inertia, sole and
    sites), left open: the compiler, the options, the geoms' default and the floor."""
    solref, solimp = _v(*s.contact_solref()), _v(*s.solimp)
    L, t, w = model.a0f + model.a0b, s.sole_thickness, s.sole_width
    mf = s.foot_mass
    foot_I = (mf * (w * w + t * t) / 12, mf * (L * L + t * t) / 12, mf * (L * L + w * w) / 12)
    cx = (model.a0f - model.a0b) / 2
    return [
        '<mujoco model="getup">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{_f(s.timestep)}" gravity="{_v(0, 0, -model.g)}" '
        f'integrator="{s.integrator}" cone="{s.cone}" impratio="{_f(s.impratio)}"/>',
        f'  <default><geom solref="{solref}" solimp="{solimp}" condim="3"/></default>',
        '  <worldbody>',
        f'    <geom name="floor" type="plane" size="20 2 0.1" contype="1" conaffinity="0" '
        f'friction="{fr}"/>',
        '    <body name="foot" pos="0 0 0">',
        '      <joint name="foot_x" type="slide" axis="1 0 0"/>',
        '      <joint name="foot_z" type="slide" axis="0 0 1"/>',
        f'      <joint name="foot_pitch" type="hinge" axis="{HINGE_AXIS}"/>',
        f'      <inertial pos="{_v(cx, 0, t / 2)}" mass="{_f(mf)}" '
        f'diaginertia="{_v(*foot_I)}"/>',
        f'      <geom name="sole" type="box" size="{_v(L / 2, w / 2, t / 2)}" '
        f'pos="{_v(cx, 0, t / 2)}" mass="0" contype="0" conaffinity="1" friction="{fr}"/>',
        '      <site name="sole" pos="0 0 0"/>',
        f'      <site name="heel" pos="{_v(-model.a0b, 0, 0)}"/>',
        f'      <site name="toe" pos="{_v(model.a0f, 0, 0)}"/>',
    ]


def _links(model: ModelParams, s: MujocoSettings, fr: str) -> list[str]:
    """The five links as nested bodies inside the foot's (each its hinge, inertia, geoms
    and end site; the shank the ankle's site), then the closing of every body and the
    foot's."""
    lines, closing = [], ['    </body>']
    indent = "      "
    for i in range(NLINK):
        pos = (0.0, 0.0, model.h0) if i == 0 else (model.a[i - 1], 0.0, 0.0)
        Ii = model.I[i]
        lines += [f'{indent}<body name="{BODY_NAMES[i]}" pos="{_v(*pos)}">',
                  f'{indent}  <joint name="{JOINTS[i]}" type="hinge" axis="{HINGE_AXIS}"/>',
                  f'{indent}  <inertial pos="{_v(model.a[i] - model.c[i], 0, 0)}" '
                  f'mass="{_f(model.m[i])}" diaginertia="{_v(Ii, Ii, Ii)}"/>']
        if i == 0:
            lines.append(f'{indent}  <site name="ankle" pos="0 0 0"/>')
        lines += [f"{indent}  {g}" for g in _link_geoms(model, i, s, fr)]
        lines.append(f'{indent}  <site name="O{i + 1}" pos="{_v(model.a[i], 0, 0)}"/>')
        closing.insert(0, f"{indent}</body>")
        indent += "  "
    return [*lines, *closing]


def _controls(q_start: tuple[float, ...], s: MujocoSettings) -> list[str]:
    """After the world: the joint locks (inactive, targets the start pose), the motors,
    the ankle's and the contacts' sensors and the ``start`` keyframe."""
    lines = ['  <equality>']
    lines += [f'    <joint name="lock{j + 1}" joint1="{JOINTS[j]}" '
              f'polycoef="{_v(q_start[j], 0, 0, 0, 0)}" active="false" '
              f'solref="{_v(2 * s.timestep, 1)}" solimp="0.99 0.999 0.001 0.5 2"/>'
              for j in range(NLINK)]
    lines += ['  </equality>', '  <actuator>']
    lines += [f'    <motor name="u{j + 1}" joint="{JOINTS[j]}" gear="1"/>'
              for j in range(NLINK)]
    geoms = [f"point{i + 1}" if s.geometry == "points" else f"link{i + 1}"
             for i in range(NLINK)]
    lines += ['  </actuator>', '  <sensor>', '    <force name="ankle_force" site="ankle"/>',
              '    <torque name="ankle_torque" site="ankle"/>',
              '    <contact name="sole" geom1="floor" geom2="sole" data="force torque pos" '
              'reduce="netforce"/>']
    lines += [f'    <contact name="{g}" geom1="floor" geom2="{g}" data="force" '
              f'reduce="netforce"/>' for g in geoms]
    lines += ['  </sensor>', '  <keyframe>',
              f'    <key name="start" qpos="{_v(0, 0, 0, *q_start)}"/>', '  </keyframe>']
    return lines


def mjcf_from_summary(summary: dict, settings: MujocoSettings = DEFAULT,
                      perturbation: dict | None = None) -> str:
    """The MJCF of a run's ``summary.json`` (optionally a perturbed body, see
    :func:`getup.sim.perturb.perturbed`; its ``kappa_scale`` scales the contact stiffness,
    :attr:`MujocoSettings.stiffness_scale`).

    Raises
    ------
    ConfigError
        A summary without a valid body, or a body MuJoCo cannot take.
    """
    from getup.sim.perturb import perturbed

    model, contact, q_start = model_from_summary(summary)
    if perturbation:
        model, contact = perturbed(model, contact, "nominal", perturbation)
        if "kappa_scale" in perturbation:
            settings = dataclasses.replace(
                settings, stiffness_scale=settings.stiffness_scale
                * float(perturbation["kappa_scale"]))
    return build_mjcf(model, contact, q_start, settings)


def compile_mjcf(xml: str):
    """``mujoco.MjModel`` of an MJCF text; MuJoCo's refusal as a ConfigError (field model)."""
    import mujoco

    try:
        return mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:
        msg = " ".join(str(exc).split())
        raise ConfigError(f"MuJoCo cannot take this body: {msg}") from None


def write_mjcf(path: str | Path, xml: str, force: bool = False) -> Path:
    """Write the MJCF text to ``path`` atomically (a temporary sibling renamed).

    Raises
    ------
    FileExistsError
        ``path`` exists and ``force`` is false (nothing is touched).
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(f"{path} is a folder")
    if path.exists() and not force:
        raise FileExistsError(f"{path} exists (use --force to replace it)")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(xml)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
