"""Simulation results: named time series, wear post-processing, phase statistics, files.

A ``Results`` holds the time vector and named series (per-axle series have shape (n, 6), axle
1 = leading first), the scenario and the run's metadata. Wear quantities are derived from the
mechanical series with ``contact`` (one formula, no copy): wear index T gamma / A with the
Hertz area of the current wheel load, regime, and wear rate (the paper's k0 x index, and the
T-gamma wear function). Per-axle values are for the axle (two wheels): force and wear rate
summed over the two wheels, index and creep per wheel.

Files: ``save(dir)`` writes ``series.npz`` (or ``series.mat``), ``summary.json`` and
``phases.csv``, each to a temporary name first, fsynced, renamed when all three are written
(summary.json last), then removes the other format's series file of an earlier save: a reader
never sees a partial file, a failed save leaves an earlier one as it was, and a folder never
holds the series of one run beside the summary of another. Every save has a ``run_id`` (a hash of its
numbers and inputs) in its summary and in its series file; ``load`` reads either format and refuses a folder whose
series and summary are not of one run.

Example
-------
>>> import numpy as np
>>> from exuloco.simulation.results import Results
>>> from exuloco.inputs.scenario import scenario
>>> t = np.linspace(0, 50, 501)
>>> r = Results(t, {"vehicle_speed": np.full(501, 12.5)}, scenario("dry-wet"), drive="dc")
>>> float(r["vehicle_speed"][-1])
12.5
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import difflib
import hashlib
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from contact import CONDITIONS, hertz_patch
from contact.wear import N_PER_MM2, paper_wear_rate, t_gamma_wear_rate, wear_index, wear_regime
from exuloco.defaults import AXLES, DEFAULT_MIN_SPEED
from exuloco.inputs.parameters import LocomotiveParameters
from exuloco.inputs.scenario import Scenario
from exuloco.io import atomic_path, fsync_folder
from exuloco.simulation.config import TractionConfig

#: the phase of a scenario without phases: the whole run after settling
WHOLE_RUN = "whole run"
#: the wear models behind the two wear totals (summary keys)
WEAR_MODELS = {
    "wear_mass_g": "the paper's law: k0 x wear index (k0 0.55 g/s per N/mm^2 dry, 0.16 wet; "
    "contact.wear.paper_wear_rate)",
    "wear_mass_t_gamma_g": "the T-gamma wear function K(T gamma / A) [ug/m/mm^2] x rolled "
    "distance x contact area (Lewis et al.; contact.wear.t_gamma_wear_rate)",
}
#: the series file of each save format
SERIES_FILES = {"npz": "series.npz", "mat": "series.mat"}
CONDITION_NAMES = tuple(CONDITIONS)  # the library's codes of the "friction_code" series


def condition_names() -> tuple[str, ...]:
    """The codes of the ``friction_code`` series: the library's, then the user conditions in
    the order registered (``contact.register``); saved with each result as ``friction_names``."""
    return tuple(CONDITIONS)


@dataclass
class Results:
    """One run: the time vector, the named series (``r["creep"]``, ``docs/SERIES.md``), the
    scenario and the run's metadata; made by ``exuloco.simulate`` or ``Results.load``.

    Parameters
    ----------
    t : ndarray
        Sample times [s], shape (n,).
    series : dict of str to ndarray
        The series by name, SI units; per-axle series of shape (n, 6), axle 1 leading.
    scenario : Scenario
        The scenario that was run.
    drive, fidelity : str
        The power circuit and the inverter model.
    params : LocomotiveParameters
        The locomotive.
    wall_time : float
        Wall-clock time of the run [s].
    slip_control : str
        Where the creep controller acts ("axle", "common", ...).
    drive_params, controller_params : dict
        The drive's and the adhesion controller's parameter overrides {field: value}.
    controller : str
        The adhesion controller's name.
    weight_transfer : bool
        Whether the request was shared by axle load.
    gains : str
        The creep controller's gain set ("designed" or "paper").
    undelivered, over_rating : list
        The stretches where the motors delivered less than commanded, and where a DC motor
        stayed above its continuous current longer than its short-time rating allows.
    config : TractionConfig or None
        The traction options as given (None for a run saved before they were stored); the
        fields above are what they resolved to (e.g. ``slip_control`` None -> "axle").
    """

    t: np.ndarray
    series: dict[str, np.ndarray]
    scenario: Scenario
    drive: str = ""
    fidelity: str = ""
    params: LocomotiveParameters = field(default_factory=LocomotiveParameters)
    wall_time: float = float("nan")
    slip_control: str = "axle"
    #: the drive's parameter overrides {field: value} (``simulate(drive_params=...)``)
    drive_params: dict = field(default_factory=dict)
    #: the adhesion controller's name and its parameter overrides
    controller: str = "threshold"
    controller_params: dict = field(default_factory=dict)
    #: the torque allocation by axle load (``simulate(weight_transfer=...)``) and the gain set
    #: of the creep controller's PI ("designed" or "paper", ``drives.slip_gains``)
    weight_transfer: bool = False
    gains: str = "designed"
    #: the stretches where the motors delivered less than commanded for longer than
    #: ``exuloco.simulation.plausibility.HOLD`` (its ``undelivered``; ``simulate`` warns of them)
    undelivered: list = field(default_factory=list)
    #: the stretches where a DC motor stayed above its continuous current for longer than its
    #: short-time rating allows (``exuloco.simulation.plausibility.over_rating``)
    over_rating: list = field(default_factory=list)
    #: the traction options the run was made with (``TractionConfig``; None for a run saved
    #: before they were stored): ``simulate(r.scenario, params=r.params, config=r.config)``
    #: runs it again
    config: TractionConfig | None = None

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.series[name]
        except KeyError:
            close = difflib.get_close_matches(name, self.series, n=3)
            raise KeyError(
                f"no series {name!r}"
                + (
                    f"; did you mean {', '.join(close)}?"
                    if close
                    else f"; series: {', '.join(self.series)}"
                )
            ) from None

    def names(self) -> list[str]:
        """The series' names."""
        return list(self.series)

    @property
    def simulated_time(self) -> float:
        """The time the run covers [s] (last sample minus first)."""
        return float(self.t[-1] - self.t[0])

    # --- statistics ------------------------------------------------------------------
    def window(self, t_start: float, t_end: float) -> np.ndarray:
        """Boolean mask of the samples in [t_start, t_end).

        Parameters
        ----------
        t_start, t_end : float
            The window [s].
        """
        return (self.t >= t_start) & (self.t < t_end)

    def phases(self) -> tuple:
        """The scenario's phases, or one "whole run" phase from the settling time (the run's
        start if it stopped before) to the end where the scenario has none."""
        if self.scenario.phases:
            return self.scenario.phases
        from exuloco.inputs.scenario import Phase

        start, end = float(self.t[0]), float(self.t[-1])
        settled = self.scenario.settling_time
        return (Phase(WHOLE_RUN, settled if start <= settled < end else start, end),)

    def phase_statistics(self) -> dict[str, dict]:
        """Mean and standard deviation per axle of creep, traction, wear index and wear rate,
        and the wear mass per axle, in each phase of the scenario (the Table 4 analog). SI."""
        table = {}
        end = float(self.t[-1])
        for phase in self.phases():
            if phase.t_start >= end:  # a run ended early (stop_speed): later phases are empty
                continue
            phase = dataclasses.replace(phase, t_end=min(phase.t_end, end))
            mask = self.window(phase.t_start, phase.t_end)
            if mask.sum() < 2:
                raise ValueError(f"phase {phase.name!r} holds fewer than two samples")
            row = {"t_start": phase.t_start, "t_end": phase.t_end}
            for name in (
                "creep",
                "tangential_force",
                "wear_index",
                "wear_rate",
                "wear_rate_t_gamma",
                "normal_force",
                "motor_torque",
                "motor_current",
            ):
                if name in self.series:
                    values = self.series[name][mask]
                    row[name + "_mean"] = values.mean(axis=0)
                    row[name + "_std"] = values.std(axis=0)
            if "wear_rate" in self.series:
                row["wear_mass"] = integrate(
                    self.t, self.series["wear_rate"], phase.t_start, phase.t_end
                )
            table[phase.name] = row
        return table

    def wear_mass(
        self, t_start: float | None = None, t_end: float | None = None, model: str = "k0"
    ) -> np.ndarray:
        """Worn rail mass per axle [kg] over [t_start, t_end) (default: after settling), by
        the paper's k0 law (``model="k0"``, series ``wear_rate``) or the T-gamma function
        (``"t_gamma"``, ``wear_rate_t_gamma``).

        Parameters
        ----------
        t_start : float, optional
            Start [s] (default: the scenario's settling time).
        t_end : float, optional
            End [s] (default: the last sample).
        model : {"k0", "t_gamma"}
            The wear law.
        """
        rates = {"k0": "wear_rate", "t_gamma": "wear_rate_t_gamma"}
        if model not in rates:
            raise ValueError(f"model = {model!r}; valid: " + ", ".join(map(repr, rates)))
        t_start = self.scenario.settling_time if t_start is None else t_start
        t_end = self.t[-1] if t_end is None else t_end
        return integrate(self.t, self[rates[model]], t_start, t_end)

    # --- edge units: the documented JSON summary --------------------------------------
    def summary(self) -> dict:
        """The stable JSON summary (units in the keys; axles 1-6 from the leading end)."""
        phases = {}
        for name, row in self.phase_statistics().items():
            phases[name] = {
                "t_start_s": row["t_start"],
                "t_end_s": row["t_end"],
                "creep_percent_mean": _list(row["creep_mean"] * 100),
                "traction_kN_mean": _list(row["tangential_force_mean"] / 1e3),
                "wear_index_mean": _list(row["wear_index_mean"] / N_PER_MM2),
                "wear_index_std": _list(row["wear_index_std"] / N_PER_MM2),
                "wear_rate_g_s_mean": _list(row["wear_rate_mean"] * 1e3),
            }
            if "motor_current_mean" in row:
                phases[name]["motor_current_A_mean"] = _list(row["motor_current_mean"])
        speed = self["vehicle_speed"]
        return {
            "drive": self.drive,
            "scenario": self.scenario.name,
            "fidelity": self.fidelity,
            "locomotive": self.params.name,
            "locomotive_sha256": self.params.fingerprint(),
            "slip_control": self.slip_control,
            "drive_params": dict(self.drive_params),
            "controller": self.controller,
            "controller_params": dict(self.controller_params),
            "gains": self.gains,
            "weight_transfer": self.weight_transfer,
            "undelivered": list(self.undelivered),
            "over_rating": list(self.over_rating),
            "simulated_time_s": self.simulated_time,
            "wall_time_s": self.wall_time,
            "real_time_factor": self.wall_time / self.simulated_time,
            "final_speed_kmh": float(speed[-1]) * 3.6,
            "phases": phases,
            "wear_mass_g": _list(self.wear_mass() * 1e3),
            **(
                {"wear_mass_t_gamma_g": _list(self.wear_mass(model="t_gamma") * 1e3)}
                if "wear_rate_t_gamma" in self.series
                else {}
            ),
            "wear_models": dict(WEAR_MODELS),
        }

    def phase_csv(self) -> str:
        """One row per phase x axle, edge units named in the header."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(
            [
                "phase",
                "t_start_s",
                "t_end_s",
                "axle",
                "creep_percent_mean",
                "creep_percent_std",
                "traction_kN_mean",
                "traction_kN_std",
                "wear_index_n_per_mm2_mean",
                "wear_index_n_per_mm2_std",
                "wear_rate_g_s_mean",
                "wear_mass_g",
            ]
        )
        for name, row in self.phase_statistics().items():
            for axle in range(AXLES):
                writer.writerow(
                    [
                        name,
                        row["t_start"],
                        row["t_end"],
                        axle + 1,
                        f"{row['creep_mean'][axle] * 100:.6g}",
                        f"{row['creep_std'][axle] * 100:.6g}",
                        f"{row['tangential_force_mean'][axle] / 1e3:.6g}",
                        f"{row['tangential_force_std'][axle] / 1e3:.6g}",
                        f"{row['wear_index_mean'][axle] / N_PER_MM2:.6g}",
                        f"{row['wear_index_std'][axle] / N_PER_MM2:.6g}",
                        f"{row['wear_rate_mean'][axle] * 1e3:.6g}",
                        f"{row['wear_mass'][axle] * 1e3:.6g}",
                    ]
                )
        return buffer.getvalue()

    # --- files ------------------------------------------------------------------------
    def _meta(self) -> dict:
        return {
            "scenario": self.scenario.to_dict(),
            "params": self.params.to_dict(),
            "drive": self.drive,
            "fidelity": self.fidelity,
            "wall_time": self.wall_time,
            "slip_control": self.slip_control,
            "drive_params": dict(self.drive_params),
            "controller": self.controller,
            "controller_params": dict(self.controller_params),
            "weight_transfer": self.weight_transfer,
            "gains": self.gains,
            "undelivered": list(self.undelivered),
            "over_rating": list(self.over_rating),
            "friction_names": list(condition_names()),
            **({} if self.config is None else {"config": self.config.to_dict()}),
        }

    def save(self, directory, format: str = "npz") -> Path:
        """Write the series (``series.npz``, or ``series.mat`` for MATLAB with
        ``format="mat"``), summary.json and phases.csv into ``directory``: all of them or,
        on a failure, none (an earlier save stays whole); the other format's series file of
        an earlier save is removed, so the folder holds one run.

        The MAT file (scipy.io, MATLAB 5 format) holds every series under its name, ``t``,
        and ``meta`` (the same JSON text as the npz's ``_meta``).

        Parameters
        ----------
        directory : str or os.PathLike
            The folder (created if missing).
        format : {"npz", "mat"}
            The series file's format.
        """
        if format not in SERIES_FILES:
            raise ValueError(
                f"format = {format!r}; valid formats: " + ", ".join(repr(k) for k in SERIES_FILES)
            )
        directory = Path(directory)
        meta = self._meta()
        run_id = _run_id(self.t, self.series, meta)
        summary = {"run_id": run_id, **self.summary()}
        csv_text = self.phase_csv()
        meta = {"run_id": run_id, **meta}
        # all three to temporary names first, renamed only when all are written (summary.json
        # last): a failure or an interrupt while writing replaces none of an earlier save's
        with contextlib.ExitStack() as files:
            summary_tmp = files.enter_context(atomic_path(directory / "summary.json"))
            csv_tmp = files.enter_context(atomic_path(directory / "phases.csv"))
            series_tmp = files.enter_context(atomic_path(directory / SERIES_FILES[format]))
            with open(series_tmp, "wb") as handle:
                if format == "mat":
                    from scipy.io import savemat

                    savemat(
                        handle,
                        {"t": self.t, "meta": json.dumps(meta), **self.series},
                        do_compression=True,
                        oned_as="column",
                    )
                else:
                    np.savez_compressed(
                        handle, t=self.t, _meta=np.array(json.dumps(meta)), **self.series
                    )
            csv_tmp.write_text(csv_text, encoding="utf-8")
            summary_tmp.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
        for other, name in SERIES_FILES.items():  # an earlier save's series in the other format
            if other != format:
                (directory / name).unlink(missing_ok=True)
        fsync_folder(directory)
        return directory

    @classmethod
    def load(cls, directory) -> Results:
        """The run saved in ``directory`` (either format).

        Parameters
        ----------
        directory : str or os.PathLike
            A folder written by ``save``.

        Raises
        ------
        ValueError
            If the folder holds no run, or series and a summary of different runs.
        """
        directory = Path(directory)
        present = [name for name in SERIES_FILES.values() if (directory / name).is_file()]
        if not present:
            raise ValueError(
                f"{directory}: not a saved run (no " + " or ".join(SERIES_FILES.values()) + ")"
            )
        try:
            summary = json.loads((directory / "summary.json").read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ValueError(f"{directory}: not a saved run (no summary.json)") from None
        candidates = [(name, *_read_series(directory / name)) for name in present]
        want = summary.get("run_id")
        mine = [c for c in candidates if c[1].get("run_id") == want]
        if len(mine) != 1:
            raise ValueError(
                f"{directory}: the files do not belong to one run (summary.json run_id "
                f"{want!r}; "
                + ", ".join(f"{n} run_id {m.get('run_id')!r}" for n, m, _, _ in candidates)
                + "): save the run again into an empty folder"
            )
        _, meta, t, series = mine[0]
        scenario = Scenario.from_dict(meta["scenario"])  # registers its user conditions
        saved = meta.get("friction_names")
        if saved is not None and tuple(saved) != condition_names() and "friction_code" in series:
            # codes of another process's table: re-coded by name into this one's
            now = {name: code for code, name in enumerate(condition_names())}
            table = np.array([now.get(name, -1) for name in saved], dtype=np.int16)
            series["friction_code"] = table[np.asarray(series["friction_code"], int)]
        from exuloco.inputs.parameters import TRAIN_KEYS  # runs saved before the train moved

        params = {k: v for k, v in meta["params"].items() if k not in TRAIN_KEYS}
        return cls(
            t,
            series,
            scenario,
            meta["drive"],
            meta["fidelity"],
            LocomotiveParameters(**params),
            meta["wall_time"],
            meta.get("slip_control", "axle"),
            meta.get("drive_params", {}),
            meta.get("controller", "threshold"),
            meta.get("controller_params", {}),
            meta.get("weight_transfer", False),
            meta.get("gains", "paper"),
            meta.get("undelivered", []),
            meta.get("over_rating", []),
            TractionConfig.from_dict(meta["config"]) if "config" in meta else None,
        )


def _run_id(t: np.ndarray, series: dict, meta: dict) -> str:
    """16 hex digits of the SHA-256 of a run's numbers and inputs (the wall time left out): the
    same run saved twice has the same id, a different run another."""
    digest = hashlib.sha256()
    for name, values in (("t", t), *sorted(series.items())):
        values = np.ascontiguousarray(values)
        digest.update(f"{name}:{values.dtype.str}:{values.shape}".encode())
        digest.update(values.tobytes())
    digest.update(
        json.dumps(
            {k: v for k, v in meta.items() if k != "wall_time"}, sort_keys=True, default=repr
        ).encode()
    )
    return digest.hexdigest()[:16]


def _read_series(path: Path) -> tuple[dict, np.ndarray, dict]:
    """(meta, t, series) of a series file, npz or mat."""
    if path.suffix == ".mat":
        from scipy.io import loadmat

        data = loadmat(path)
        meta = json.loads(str(np.squeeze(data["meta"])))
        # 1-D series were written as columns (n, 1)
        series = {
            k: (v[:, 0] if v.ndim == 2 and v.shape[1] == 1 else v)
            for k, v in data.items()
            if not k.startswith("__") and k not in ("t", "meta")
        }
        return meta, np.asarray(data["t"]).ravel(), series
    with np.load(path) as data:
        meta = json.loads(str(data["_meta"]))
        series = {k: data[k] for k in data.files if k not in ("t", "_meta")}
        return meta, data["t"], series


def _list(values) -> list[float]:
    return [float(v) for v in np.atleast_1d(values)]


def integrate(t: np.ndarray, values: np.ndarray, t_start: float, t_end: float) -> np.ndarray:
    """Trapezoidal integral of ``values`` (n,) or (n, k) over [t_start, t_end] (linear
    interpolation at the window edges)."""
    inside = (t > t_start) & (t < t_end)
    times = np.concatenate([[t_start], t[inside], [t_end]])
    values = np.asarray(values, dtype=float)
    flat = values.reshape(len(t), -1)
    columns = [np.interp(times, t, flat[:, j]) for j in range(flat.shape[1])]
    result = np.array([np.trapezoid(c, times) for c in columns])
    return result.reshape(values.shape[1:]) if values.ndim > 1 else result[0]


def add_wear(series: dict[str, np.ndarray], params: LocomotiveParameters) -> dict[str, np.ndarray]:
    """Derive the wear series from per-axle ``creep``, ``tangential_force`` (axle, N),
    ``normal_force`` (axle, N), ``friction_code`` (index into ``condition_names()``) and
    ``vehicle_speed``; returns a new dict with wear_index [Pa], wear_regime, wear_rate [kg/s,
    paper k0] and wear_rate_t_gamma [kg/s] per axle added."""
    out = dict(series)
    wheel_load = np.maximum(np.asarray(series["normal_force"], dtype=float) / 2, 1.0)
    patch = hertz_patch(
        wheel_load,
        params.wheel_radius,
        params.rail_crown_radius,
        params.youngs_modulus,
        params.poisson_ratio,
    )
    wheel_force = np.asarray(series["tangential_force"], dtype=float) / 2
    index = wear_index(wheel_force, series["creep"], patch.area)
    out["wear_index"] = index
    out["wear_regime"] = wear_regime(index)
    codes = np.asarray(series["friction_code"], dtype=int)
    rate = np.zeros_like(index)
    for code, name in enumerate(condition_names()):
        on = codes == code
        if not np.any(on):
            continue
        rate[on] = 2 * paper_wear_rate(index[on], name)  # two contacts per axle
    out["wear_rate"] = rate
    # the rolled distance rate at the creep law's floor below it: index x speed is then the
    # frictional power F w / A the regularised creep (s = w / max(|V|, v_reg)) implies, so a
    # wheel spinning at standstill wears the rail (rail burn) instead of wearing nothing
    speed = np.maximum(np.abs(np.asarray(series["vehicle_speed"], dtype=float)), DEFAULT_MIN_SPEED)[
        :, None
    ]
    out["wear_rate_t_gamma"] = 2 * t_gamma_wear_rate(index, speed, patch.area)
    return out
