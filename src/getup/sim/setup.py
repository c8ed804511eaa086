"""What ``getup simulate`` does, as one library call: a simulation (or a Monte Carlo) of a
run's plan from the command's words, with every rule of the command (the label and folder,
the destination's check, MuJoCo's settings and sensors from the options, the body MuJoCo
must accept), the lines it prints and its exit code.

:func:`setup_simulation` builds a :class:`SimulationSetup`; its
:meth:`SimulationSetup.simulate` is the simulation. The command line and the sweep's
``[simulate]`` call these, so a Python user gets the command's simulation bit for bit::

    setup = getup.setup_simulation("runs/T1", "qp")
    result = setup.simulate()
    print("\\n".join(setup.lines(result)))
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from getup.io.outputs import MONTECARLO, SIMULATION, Kind, check_output
from getup.io.records import ConfigError
from getup.io.runs import Run, as_run
from getup.io.sims import check_label
from getup.sim import DT, ENGINES
from getup.sim.mujoco.sensors import NOISE, Sensors
from getup.sim.mujoco.settings import MujocoSettings


@dataclass(frozen=True)
class SimulationSetup:
    """A simulation ready to run, as ``getup simulate`` builds it.

    Attributes
    ----------
    run : Run
        The run whose plan is played (read once, checked by the run-folder reader).
    controller : str
        The controller's kind (:data:`getup.sim.controllers.KINDS`).
    label : str or None
        The folder name under ``RUN/sim`` as given (None: the controller's).
    folder : Path
        ``RUN/sim/<label>`` of one simulation, ``RUN/sim/mc-<label>`` of a Monte Carlo.
    samples : int or None
        A Monte Carlo of this many perturbed samples; None or 0: one simulation.
    engine : {'getup', 'mujoco'}
    dt : float
    contact : {'nominal', 'sharp'}
    seed, kick, jobs : int, float, int
        The Monte Carlo's seed, kick (rad/s) and samples at a time.
    settings, sensors : MujocoSettings, Sensors or None
        MuJoCo's settings and the controller's sensors (``engine="mujoco"`` only).
    force : bool
        Replace an earlier simulation (or Monte Carlo) of this label.
    """

    run: Run
    controller: str
    label: str | None
    folder: Path
    samples: int | None
    engine: str
    dt: float
    contact: str
    seed: int
    kick: float
    jobs: int
    settings: MujocoSettings | None
    sensors: Sensors | None
    force: bool

    @property
    def kind(self) -> Kind:
        """The output's kind: a simulation, or a Monte Carlo (:mod:`getup.io.outputs`)."""
        return MONTECARLO if self.samples else SIMULATION

    def simulate(self) -> dict[str, Any]:
        """Run it and write its folder: the summary of one simulation
        (:func:`getup.sim.simulate.simulate`, or MuJoCo's), or a Monte Carlo's results
        (:func:`getup.sim.montecarlo.run_montecarlo`)."""
        mujoco = ({"settings": self.settings, "sensors": self.sensors}
                  if self.engine == "mujoco" else {})
        if self.samples:
            from getup.sim.montecarlo import run_montecarlo

            extra = {"engine": "mujoco", **mujoco} if mujoco else {}
            return run_montecarlo(self.run, self.controller, n=self.samples, seed=self.seed,
                                  kick=self.kick, label=self.label, dt=self.dt, jobs=self.jobs,
                                  contact=self.contact, force=self.force, **extra)
        if mujoco:
            from getup.sim.mujoco.loop import simulate as simulate_mujoco

            return simulate_mujoco(self.run, self.controller, dt=self.dt, label=self.label,
                                   force=self.force, **mujoco)
        from getup.sim.simulate import simulate

        return simulate(self.run, self.controller, dt=self.dt, contact=self.contact,
                        label=self.label, force=self.force)

    def lines(self, result: dict[str, Any]) -> list[str]:
        """The lines ``getup simulate`` prints for ``result`` (what :meth:`simulate`
        returned): the verdict, the preflight's refusal, the landings."""
        if self.samples:
            r = result
            rec = r["success_rate_recoverable"]
            return [f"{r['done']}/{r['n']} samples, success {r['success_rate']:.3f} (95 % CI "
                    f"{r['ci95'][0]:.3f}-{r['ci95'][1]:.3f}); recoverable kicks "
                    f"{r['recoverable']}: {'—' if rec is None else f'{rec:.3f}'}; "
                    f"{r['wall_s']:.1f} s -> {self.folder}"]
        s = result
        fall = s["fall"]
        what = "no fall" if fall is None else f"fall ({fall['kind']}) at {fall['t']:.3f} s"
        div = s["divergence_t"]
        verdict = "success" if s["success"] else "FAILED"
        if s["failed_rules"]:
            verdict += f" ({'; '.join(s['failed_rules'])})"
        lines = [f"{s['controller']['kind']}: {verdict}, {what}, "
                 f"max error {s['max_error']:.4f} rad, error > 0.1 rad "
                 f"{'never' if div is None else f'from {div:.3f} s'}, {s['wall_s']:.2f} s "
                 f"-> {self.folder}"]
        pre = s["controller"].get("preflight")
        if pre and not pre["ok"]:
            lines.append(f"preflight: {pre['detail']}")
        if (self.folder / "summary.json").is_file():  # what was written
            from getup.sim.landings import landings_line, simulation_landings

            lines.append(landings_line(simulation_landings(self.run.path, self.folder.name)))
        return lines

    def exit_code(self, result: dict[str, Any]) -> int:
        """``getup simulate``'s exit code for ``result``: 0 success (every sample's), 1 a
        failure, 130 a Monte Carlo interrupted."""
        if self.samples:
            if result["interrupted"]:
                return 130
            return 0 if result["success_rate"] == 1 else 1
        return 0 if result["success"] else 1


def mujoco_xml(summary: dict, geometry: str | None = None) -> str:
    """The MJCF of a run's body (``summary``: its summary.json) with MuJoCo's default
    settings, ``geometry`` if given, compiled once to be sure MuJoCo takes it.

    Raises
    ------
    ConfigError
        A body or geometry MuJoCo cannot take.
    """
    from getup.sim.mujoco.mjcf import compile_mjcf, mjcf_from_summary

    xml = mjcf_from_summary(summary, mujoco_settings(geometry))
    compile_mjcf(xml)
    return xml


def mujoco_settings(geometry: str | None = None) -> MujocoSettings:
    """MuJoCo's default settings, with the contact ``geometry`` if given."""
    return MujocoSettings() if geometry is None else MujocoSettings(geometry=geometry)


def mujoco_sensors(noise: bool = False, delay: int = 0,
                   estimator: str | None = None) -> Sensors:
    """The controller's sensors: noisy (:data:`getup.sim.mujoco.sensors.NOISE`) or exact,
    ``delay`` control periods late, with the ``estimator`` (None: 'none')."""
    return Sensors(**(NOISE if noise else {}), delay=delay, estimator=estimator or "none")


def setup_simulation(run: Run | str | Path, controller: str = "qp", *,
                     label: str | None = None, dt: float = DT, contact: str = "nominal",
                     engine: str = "getup", geometry: str | None = None, noise: bool = False,
                     delay: int = 0, estimator: str | None = None, samples: int | None = None,
                     seed: int = 0, kick: float = 0.2, jobs: int = 2,
                     force: bool = False) -> SimulationSetup:
    """The simulation ``getup simulate RUN ...`` runs, from the command's words.

    Parameters
    ----------
    run : Run, str or Path
        The run folder (or a run read from one).
    controller : str
        The controller (:data:`getup.sim.controllers.KINDS`).
    label : str, optional
        Folder name under ``RUN/sim``; None: the controller's.
    dt : float
        Step of plant and controller, s (:data:`getup.sim.DT_RANGE`).
    contact : {'nominal', 'sharp'}
        The plant's law (getup's engine).
    engine : {'getup', 'mujoco'}
    geometry, noise, delay, estimator
        MuJoCo's contact geometry and the controller's sensors (``engine="mujoco"`` only).
    samples : int, optional
        A Monte Carlo of this many samples (with ``seed``, ``kick``, ``jobs``).
    force : bool
        Replace an earlier simulation (or Monte Carlo) of this label.

    Returns
    -------
    SimulationSetup

    Raises
    ------
    ConfigError
        ``label`` not a folder name, ``engine`` unknown, a MuJoCo option with getup's engine
        (or getup's ``contact`` with MuJoCo's), or a body MuJoCo cannot take (the message
        names the run); the other arguments are checked by the simulation itself, before
        any work.
    RunFormatError
        A run folder the reader refuses.
    RunDestinationError
        The folder may not be written (:func:`getup.io.outputs.check_output`).
    """
    check_label(label)
    if engine not in ENGINES:
        raise ConfigError(f"{engine!r} is not one of {', '.join(ENGINES)}", field="engine")
    if engine != "mujoco":
        for name, value in (("geometry", geometry), ("noise", noise), ("delay", delay),
                            ("estimator", estimator)):
            if value:
                raise ConfigError("only with engine 'mujoco'", field=name)
    elif contact != "nominal":
        raise ConfigError(f"{contact!r} is getup's law; with engine 'mujoco' the contact is "
                          f"MuJoCo's own (only 'nominal')", field="contact")
    where = run.path if isinstance(run, Run) else run  # as the caller named it
    run = as_run(run)
    name = label or controller
    folder = run.path / "sim" / (f"mc-{name}" if samples else name)
    check_output(folder, MONTECARLO if samples else SIMULATION, force=force)
    settings = sensors = None
    if engine == "mujoco":
        settings = mujoco_settings(geometry)
        sensors = mujoco_sensors(noise, delay, estimator)
        try:
            mujoco_xml(run.summary, geometry)  # a body MuJoCo refuses, before any work
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
    return SimulationSetup(run, controller, label, folder, samples, engine, dt, contact, seed,
                           kick, jobs, settings, sensors, force)
