"""The controller-design report's figures (:mod:`studies.controllers`): current loops, the
creep loop on the rig and of every power circuit, the coupled run, the AC drive's field
weakening, detuning and delay. :func:`figures` draws them all from the study's results
(``analysis.run_study``'s) into a folder; :func:`figure_files` names them without drawing.
"""

from __future__ import annotations

import math
from pathlib import Path

import control
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from contact import condition as friction_condition
from drives import ACDrive
from exuloco.plotting.figures import save_figure
from studies.controllers.analysis import (
    AC_INVERTER_DELAY,
    CIRCUITS,
    CONDITIONS,
    COUPLED_DRIVE,
    COUPLED_SCENARIO,
    DESIGN_POINT,
    DRIVES,
    GAIN_SETS,
    KMH_PER_MS,
    SPEED,
    drive_torque_response,
)

STYLE = {"dc": dict(color="tab:blue", ls="-"), "ac": dict(color="tab:red", ls="--")}
COND_COLOURS = {"dry": "tab:orange", "polach-wet": "tab:blue", "wet": "tab:green"}
CIRCUIT_STYLE = {
    "designed": dict(color="tab:blue", ls="-"),
    "paper": dict(color="tab:red", ls="--"),
}
#: Hz per rad/s
HZ = 1 / (2 * math.pi)


def _hz(w: float) -> str:
    return "-" if not np.isfinite(w) else f"{w * HZ:.2f}"


def _freq(sys, omega):
    if sys.isdtime(strict=True):
        omega = omega[omega < math.pi / sys.dt]
    resp = control.frequency_response(sys, omega)
    h = np.asarray(resp.complex).ravel()
    return omega, 20 * np.log10(np.abs(h)), np.degrees(np.unwrap(np.angle(h)))


def fig_current_bode(loops, out: Path) -> Path:
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    omega = np.geomspace(1, 3e4, 2000)
    for loop, style in zip(loops, ("b-", "b:", "r-", "r:")):
        w, mag, ph = _freq(loop.open_loop, omega)
        ax1.semilogx(w * HZ, mag, style, label=loop.name)
        ax2.semilogx(w * HZ, ph, style)
    ax1.axhline(0, color="0.5", lw=0.8)
    ax2.axhline(-180, color="0.5", lw=0.8)
    ax1.set_ylabel("|L| [dB]")
    ax2.set_ylabel("phase L [deg]")
    ax2.set_xlabel("frequency [Hz]")
    ax2.set_ylim(-360, 0)
    ax1.set_ylim(-60, 60)
    ax1.legend(fontsize=8)
    ax1.set_title(
        "Current loops, open loop L = PI x plant (DC armature; AC each FOC axis)", fontsize=10
    )
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return save_figure(fig, out / "current_loops_bode.png")


def fig_current_step(loops, cuts, out: Path) -> Path:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    t = np.linspace(0, 0.04, 2001)
    for loop, style in zip(loops, ("b-", "b:", "r-", "r:")):
        _, y = control.step_response(loop.closed_loop, t)
        ax1.plot(t * 1e3, np.ravel(y), style, label=loop.name)
    for drive, style in (("dc", "bo"), ("ac", "r^")):
        _, y = control.step_response(drive_torque_response(drive), t)
        y = np.ravel(y) / float(np.ravel(y)[-1])
        ax1.plot(
            t[::80] * 1e3,
            y[::80],
            style,
            ms=4,
            mfc="none",
            label=f"{drive.upper()} drive.linearize(), torque",
        )
    ax1.set_xlabel("time [ms]")
    ax1.set_ylabel("closed-loop step response [-]")
    ax1.set_title("Linear: current (= torque at fixed flux) step", fontsize=10)
    ax1.legend(fontsize=7)
    for (label, (tt, torque)), style in zip(cuts.items(), ("b-", "r--", "r-")):
        ax2.plot(
            tt * 1e3,
            torque / 1e3,
            style,
            lw=1 if "switching" in label else 1.6,
            alpha=0.6 if "switching" in label else 1,
            label=label,
        )
    ax2.set_xlabel("time [ms]")
    ax2.set_ylabel("motor torque [kN m]")
    ax2.set_title("Nonlinear drives: 40 % torque cut at t = 0 (130 rad/s)", fontsize=10)
    ax2.set_xlim(0, 40)
    ax2.legend(fontsize=8)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, out / "current_loops_step.png")


def fig_operating_points(rig, points, out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(8, 4.5))
    creep = np.linspace(0, 0.3, 1500)
    load = rig.setup.axle_load
    for name in CONDITIONS:
        c = friction_condition(name)
        force = np.array([rig.force(s, SPEED, c) for s in creep])
        ax.plot(creep * 100, force / 1e3, color=COND_COLOURS[name], label=name)
    for p in points:
        ax.plot(
            p.creep * 100,
            p.force / 1e3,
            "o" if p.side == "stable" else "x",
            color=COND_COLOURS[p.condition],
            ms=8,
            mew=2,
        )
    request = rig.torque_request(SPEED) * rig.setup.gear_ratio / rig.setup.wheel_radius
    ax.axhline(request / 1e3, color="k", ls="--", lw=1, label="notch-8 request")
    ax.axvline(rig.controller.threshold * 100, color="0.5", ls=":", label="threshold 4 %")
    ax.set_xlabel("creep [%]")
    ax.set_ylabel("axle tangential force [kN]")
    ax.set_title(
        f"Operating points (o stable side, x falling side), 45 km/h, axle load {load / 1e3:.0f} kN",
        fontsize=10,
    )
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_xlim(0, 30)
    fig.tight_layout()
    return save_figure(fig, out / "creep_operating_points.png")


def fig_creep_bode(loops: dict, out: Path) -> Path:
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    omega = np.geomspace(0.05, 3000, 1500)
    for (drive, name, side), (_, loop) in loops.items():
        w, mag, ph = _freq(loop.open_loop, omega)
        style = dict(
            color=COND_COLOURS[name], ls=STYLE[drive]["ls"], lw=1.5 if side == "stable" else 0.8
        )
        ax1.semilogx(w * HZ, mag, label=f"{drive.upper()} {name} {side}", **style)
        ax2.semilogx(w * HZ, ph, **style)
    ax1.axhline(0, color="0.5", lw=0.8)
    for k in (180, -180, -540):
        ax2.axhline(k, color="0.5", lw=0.8)
    ax1.set_ylabel("|L| [dB]")
    ax2.set_ylabel("phase L [deg]")
    ax2.set_xlabel("frequency [Hz]")
    ax1.set_ylim(-80, 60)
    ax1.legend(fontsize=7, ncol=2)
    ax1.set_title(
        "Creep loop, open loop L = request x PI(z) x ZOH(rig) (thick: stable side)", fontsize=10
    )
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return save_figure(fig, out / "creep_loop_bode.png")


def fig_creep_step(loops: dict, out: Path) -> Path:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    n = 2000
    for (drive, name, side), (_, loop) in loops.items():
        ax = axes[0 if side == "stable" else 1]
        t, y = control.step_response(loop.closed_loop, np.arange(n) * loop.closed_loop.dt)
        ax.plot(
            t,
            np.ravel(y),
            color=COND_COLOURS[name],
            ls=STYLE[drive]["ls"],
            label=f"{drive.upper()} {name}",
        )
    for ax, side in zip(axes, ("stable side", "falling side (open-loop unstable)")):
        ax.set_title(f"Creep step response, {side}", fontsize=10)
        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("creep / creep reference [-]")
    fig.tight_layout()
    return save_figure(fig, out / "creep_loop_step.png")


def fig_rig(runs: dict, name: str, times, out: Path) -> Path:
    t1, t2, end = times
    fig, axes = plt.subplots(
        3, 3, figsize=(13, 8.5), sharex="col", gridspec_kw=dict(width_ratios=(2, 1, 1))
    )
    spans = ((0, end), (t1 - 0.2, t1 + 1.8), (t2 - 0.2, t2 + 1.8))
    for drive in DRIVES:
        r = runs[(name, drive)]
        for col, (a, b) in enumerate(spans):
            m = (r.t >= a) & (r.t <= b)
            kw = dict(color=STYLE[drive]["color"], ls=STYLE[drive]["ls"], lw=1.3)
            axes[0, col].plot(r.t[m], r.creep[m] * 100, label=drive.upper(), **kw)
            axes[1, col].plot(r.t[m], r.axle_torque[m] / 1e3, label=f"{drive.upper()} torque", **kw)
            axes[2, col].plot(r.t[m], r.tangential_force[m] / 1e3, **kw)
            if drive == "dc":
                axes[1, col].plot(
                    r.t[m],
                    r.torque_request[m] * r.setup.gear_ratio / 1e3,
                    color="0.4",
                    ls=":",
                    lw=1,
                    label="request",
                )
                axes[0, col].axhline(r.threshold * 100, color="0.5", ls=":", lw=1)
    axes[0, 0].set_ylabel("creep [%]")
    axes[1, 0].set_ylabel("axle torque [kN m]")
    axes[2, 0].set_ylabel("tangential force [kN]")
    for ax in axes[2]:
        ax.set_xlabel("time [s]")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
        for t in (t1, t2):
            ax.axvline(t, color="0.7", lw=0.8)
    axes[0, 0].legend(fontsize=8)
    axes[1, 0].legend(fontsize=8)
    load = runs[(name, "dc")].setup.axle_load
    axes[0, 0].set_title(
        f"Rig: dry -> {name} at {t1:g} s -> dry at {t2:g} s, axle load {load / 1e3:.0f} kN",
        fontsize=10,
    )
    axes[0, 1].set_title("dry -> wet", fontsize=10)
    axes[0, 2].set_title("wet -> dry", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, out / f"rig_{name}.png")


def _loop_response(loop, omega):
    """(f [Hz], |L| [dB], phase [deg] unwrapped from the lowest frequency) of a sampled loop."""
    w, mag, ph = _freq(loop, omega)
    return w * HZ, mag, ph


def fig_circuit_bode(drive: str, design: dict, out: Path) -> Path:
    """Bode plot of the open loop -C(z) ZOH(P) at the design point, designed against paper."""
    fig = Figure(figsize=(8, 6.5))
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    omega = np.geomspace(2 * math.pi * 1e-3, 2 * math.pi * 500, 1500)
    for gs in GAIN_SETS:
        loop = design[gs]
        f, mag, ph = _loop_response(loop.open_loop, omega)
        label = f"{gs}: PM {loop.phase_margin:.0f} deg at {_hz(loop.gain_crossover)} Hz" + (
            "" if loop.closed_loop_stable else ", closed loop UNSTABLE"
        )
        ax1.semilogx(f, mag, label=label, **CIRCUIT_STYLE[gs])
        ax2.semilogx(f, ph, **CIRCUIT_STYLE[gs])
        if math.isfinite(loop.gain_crossover):
            at = np.interp(loop.gain_crossover * HZ, f, ph)
            ax1.plot(loop.gain_crossover * HZ, 0.0, "o", color=CIRCUIT_STYLE[gs]["color"])
            ax2.plot(loop.gain_crossover * HZ, at, "o", color=CIRCUIT_STYLE[gs]["color"])
    ax1.axhline(0, color="0.5", lw=0.8)
    for k in (-180, -540):
        ax2.axhline(k, color="0.5", lw=0.8)
    ax1.set_ylabel("|L| [dB]")
    ax2.set_ylabel("phase L [deg]")
    ax2.set_xlabel("frequency [Hz]")
    ax1.set_ylim(-80, 60)
    ax1.legend(fontsize=8)
    cond, speed, side = DESIGN_POINT
    ax1.set_title(
        f"{drive}: creep loop L = -C(z) ZOH(P), {cond} {speed * KMH_PER_MS:.0f} km/h, "
        f"leading axle at its {side} (design point)",
        fontsize=10,
    )
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return save_figure(fig, out / f"creep_loop_bode_{drive}.png")


def fig_coupled(cmp: dict, out: Path) -> Path:
    """The controlled axle's creep in the four coupled runs over the wet phase."""
    fig = Figure(figsize=(11, 7))
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 2, sharex=True).ravel()
    for ax, (case, r) in zip(axes, cmp["runs"].items()):
        m = cmp["measured"][case]
        t = np.asarray(r.t)
        show = t >= cmp["wet"] - 0.5
        k = m["axle"]
        ax.plot(
            t[show],
            np.asarray(r["creep"])[show, k] * 100,
            color="tab:blue",
            lw=1,
            label=f"axle {k + 1} creep",
        )
        cut_ax = ax.twinx()
        cut_ax.plot(
            t[show],
            np.asarray(r["creep_cut"])[show].max(axis=1) * 100,
            color="tab:red",
            lw=0.8,
            alpha=0.7,
        )
        cut_ax.set_ylabel("cut [%] (red)", color="tab:red", fontsize=8)
        ax.axvspan(m["start"], m["end"], color="0.9", zorder=0, label="window measured")
        fixed, lt = (cmp["linear"][case][kind] for kind in ("fixed loads", "load transfer"))
        if "decay_time" in m:
            text = (
                f"decay {m['decay_time']:.2f} s; linear {fixed.time_constant:.2f} s "
                f"(fixed loads), {lt.time_constant:.2f} s (load transfer)"
            )
        elif "sigma" in m:
            text = (
                f"{m['frequency']:.3f} Hz, sigma {m['sigma']:+.2f} /s; linear "
                f"{fixed.frequency:.3f} Hz, {fixed.pole.real:+.2f} /s (fixed loads), "
                f"{lt.frequency:.3f} Hz, {lt.pole.real:+.2f} /s (load transfer)"
            )
        else:
            text = (
                f"hunting {m['frequency']:.3f} Hz; linear {fixed.frequency:.3f} Hz "
                f"(fixed loads), {lt.frequency:.3f} Hz (load transfer)"
            )
        ax.set_title(f"{case}\n{text}", fontsize=8)
        ax.set_ylabel("creep [%]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    for ax in axes[2:]:
        ax.set_xlabel("time [s]")
    fig.suptitle(
        f"{COUPLED_DRIVE} on {COUPLED_SCENARIO} (coupled 21-DOF run): the "
        "controlled axle after dry -> wet",
        fontsize=10,
    )
    fig.tight_layout()
    return save_figure(fig, out / "coupled_small_signal.png")


def fig_field_weakening(averaged: dict, switching: dict, old, out: Path) -> Path:
    """The fastest speed ramp's torque error and current (averaged and switching inverter),
    and ``old``, the first design's flux law on that ramp with the trip lifted
    (``ac_robustness``'s ``runaway``; None: not drawn)."""
    fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(9, 8.5), sharex=True)
    top = max(averaged)
    for label, run, style in (
        ("averaged", averaged[top], "r-"),
        ("switching 1 kHz (20 ms means)", switching.get(top), "k-"),
    ):
        if run is None:
            continue
        n = 20 if "switching" in label else 1
        m = len(run["torque"]) // n * n
        w = run["speed"][:m].reshape(-1, n).mean(1)
        e = run["torque"][:m].reshape(-1, n).mean(1) / run["command"][:m].reshape(-1, n).mean(1)
        ax1.plot(w * 0.508 / (90 / 17) * KMH_PER_MS, 100 * (e - 1), style, lw=1, label=label)
        ax2.plot(
            run["speed"] * 0.508 / (90 / 17) * KMH_PER_MS,
            run["current"],
            style,
            lw=0.8,
            alpha=0.8,
            label=label.split(" (")[0],
        )
    if old is not None:
        ax3.plot(
            old["speed"] * 0.508 / (90 / 17) * KMH_PER_MS,
            old["torque"] / 1e3,
            "b-",
            lw=1,
            label="torque, first design's flux law (no forcing, no voltage feedback), trip lifted",
        )
        ax3.plot(
            old["speed"] * 0.508 / (90 / 17) * KMH_PER_MS,
            old["command"] / 1e3,
            "k--",
            lw=0.8,
            label="command",
        )
        ax3.set_ylabel("torque [kN m]")
        ax3.legend(fontsize=8)
        ax3.grid(alpha=0.3)
    limit = ACDrive().controller.params.max_current
    ax2.axhline(limit, color="0.4", ls="--", lw=0.8, label="current limit")
    ax1.set_ylabel("torque - command [%]")
    ax1.set_ylim(-10, 10)
    ax2.set_ylabel("stator current, phase peak [A]")
    ax3.set_xlabel("speed [km/h]")
    ax1.set_title(f"Speed ramp at {top:.0f} rad/s^2 (motor), constant-power command", fontsize=10)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, out / "ac_field_weakening.png")


def fig_detuning(rows: list, out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(8, 4.5))
    points = sorted({(r["torque_reference"], r["speed"]) for r in rows})
    for (torque, speed), colour in zip(points, ("tab:red", "tab:blue")):
        sel = [r for r in rows if (r["torque_reference"], r["speed"]) == (torque, speed)]
        k = np.array([r["ratio"] for r in sel])
        label = f"{torque / 1e3:.2f} kN m at {speed * 0.508 / (90 / 17) * KMH_PER_MS:.0f} km/h"
        ax.plot(
            100 * (k - 1),
            [100 * (r["torque_ratio"] - 1) for r in sel],
            "o",
            color=colour,
            label=label + ", torque (simulated)",
        )
        ax.plot(
            100 * (k - 1),
            [100 * (r["textbook_torque_ratio"] - 1) for r in sel],
            "-",
            color=colour,
            label=label + ", torque (textbook)",
        )
        ax.plot(
            100 * (k - 1),
            [100 * (r["flux_ratio"] - 1) for r in sel],
            "s",
            color=colour,
            mfc="none",
            label=label + ", flux (simulated)",
        )
        ax.plot(
            100 * (k - 1),
            [100 * (r["textbook_flux_ratio"] - 1) for r in sel],
            "--",
            color=colour,
            label=label + ", flux (textbook)",
        )
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xlabel("rotor-resistance estimate error [%]")
    ax.set_ylabel("steady error [%]")
    ax.set_title("Indirect FOC detuning: torque and rotor-flux error", fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, out / "ac_detuning.png")


def fig_delay(loops: dict, simulated, out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(8, 4))
    t = np.linspace(0, 0.04, 4001)
    for (label, item), style in zip(loops.items(), ("b:", "r-")):
        _, y = control.step_response(item["closed"], t)
        ax.plot(t * 1e3, np.ravel(y), style, label=f"current loop, dead time, {label}")
    ts, torque = simulated
    ax.plot(
        ts * 1e3,
        (torque - 2000.0) / 2000.0,
        "k--",
        lw=1,
        label="simulated drive, first-order delay, designed for it (torque)",
    )
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("step response [-]")
    ax.set_title(
        f"AC current loop with a {AC_INVERTER_DELAY * 1e3:.1f} ms converter delay", fontsize=10
    )
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, out / "ac_delay_step.png")


def figure_files() -> list[str]:
    """The report's figures' file names, in the order :func:`figures` draws them."""
    return [
        "current_loops_bode.png",
        "current_loops_step.png",
        "ac_field_weakening.png",
        "ac_detuning.png",
        "ac_delay_step.png",
        "creep_operating_points.png",
        "creep_loop_bode.png",
        "creep_loop_step.png",
        *(f"creep_loop_bode_{drive}.png" for drive in CIRCUITS),
        "coupled_small_signal.png",
        "rig_polach-wet.png",
        "rig_wet.png",
    ]


def figures(results: dict, out: Path) -> dict[str, str]:
    """Draw the report's figures into ``out`` from ``results`` (``analysis.run_study``'s);
    return {figure: file name}, in :func:`figure_files`'s order."""
    robust = results["robust"]
    made = [
        fig_current_bode(results["loops"], out),
        fig_current_step(results["loops"], results["cuts"], out),
        fig_field_weakening(robust["averaged"], robust["switching"], robust["runaway"], out),
        fig_detuning(robust["detune"], out),
        fig_delay(robust["loops"], robust["step"], out),
        fig_operating_points(results["rigs"]["dc"], results["points"], out),
        fig_creep_bode(results["creep"], out),
        fig_creep_step(results["creep"], out),
        *(
            fig_circuit_bode(d, item["design"], out)
            for d, item in results["circuits"]["circuits"].items()
        ),
        fig_coupled(results["coupled"], out),
        fig_rig(results["runs"], "polach-wet", results["times"], out),
        fig_rig(results["runs"], "wet", results["times"], out),
    ]
    return {Path(f).stem: Path(f).name for f in made}


# --- every number, table and chosen sentence of the report, as template fields ----------------
