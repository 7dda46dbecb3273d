"""The simulation loop: observe, control, arbitrate torques, integrate, record, check events.

:func:`simulate` advances a :class:`~terramech.sim.dynamics.BatchModel` (one rover or
many) until every rover has finished: at the end of the path (``completed``), at
the time limit (``time_limit``), stuck (``stuck``: slower than ``stuck_speed``
with every driven wheel in regime ``spin`` for ``stuck_time``) or stalled (``stalled``:
as slow, with no driven wheel propelling -- each in regime ``stall`` at its motor's limit or
in ``spin``, not all spinning -- for ``stuck_time``: a motor-limited rover that stopped and
cannot start again).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .dynamics import BatchModel, State, step
from .torques import REGIMES

__all__ = ["SimulationSettings", "BatchResult", "simulate", "simulate_reference", "WHEEL_CHANNELS", "ENERGY_TERMS"]

# per-wheel channels recorded in the timeseries, with their units
WHEEL_CHANNELS = {
    "normal_load": "N", "sinkage": "m", "slip": "-", "tractive_force": "N", "resistance": "N",
    "motor_torque": "N m", "brake_torque": "N m", "angular_speed": "rad/s", "regime": "-",
}
ROVER_CHANNELS = {
    "time": "s", "position": "m", "elevation": "m", "speed": "m/s", "target_speed": "m/s", "slope": "rad",
    "energy": "J",
}
ENERGY_TERMS = ("slip", "compaction", "bulldozing", "rolling", "brake")


@dataclass(frozen=True)
class SimulationSettings:
    """Numerical settings of a run (SI)."""

    time_step: float = 0.01
    time_limit: float = 1200.0
    stuck_time: float = 5.0
    stuck_speed: float = 0.01
    record_every: int = 1
    record: bool = True


@dataclass
class BatchResult:
    """What a batch run produced: per-rover summaries and (optionally) recorded channels."""

    names: list
    wheel_names: list
    termination: list
    summary: list
    timeseries: dict = field(default_factory=dict)   # name -> array (T, B) or (T, B, W)
    units: dict = field(default_factory=dict)
    terrain: object = None

    def __repr__(self):
        rows = len(next(iter(self.timeseries.values()))) if self.timeseries else 0
        ends = ", ".join(f"{n}: {t}" for n, t in list(zip(self.names, self.termination))[:3])
        more = f", ... ({len(self.names)} rovers)" if len(self.names) > 3 else ""
        return f"BatchResult({ends}{more}; {rows} recorded rows)"


def simulate(model: BatchModel, settings: SimulationSettings, *, progress=None) -> BatchResult:
    """Run every rover of ``model`` to its end with the compiled kernel.

    ``progress(fraction)`` is called between chunks of steps with the smallest fraction of
    its path a running rover has driven, and at the end with the fraction driven.
    """
    from .batch import pack, run_packed, summarise, timeseries

    b, w = model.wheel.diameter.shape
    if settings.record:
        _check_recording_size(-(-step_count(settings) // settings.record_every), b, w)
    packed = pack(model, settings)
    ss, omega, aw, records = run_packed(packed, progress=progress)
    summaries = summarise(packed, ss, omega, aw)
    return BatchResult(names=list(model.names), wheel_names=list(model.wheel_names),
                       termination=[s["termination"] for s in summaries], summary=summaries,
                       timeseries=timeseries(packed, records) if settings.record else {},
                       units={**ROVER_CHANNELS, **WHEEL_CHANNELS}, terrain=model.terrain)


def step_count(settings: SimulationSettings) -> int:
    """Steps of a run of these settings."""
    from .batch import step_count as count

    return count(settings.time_limit, settings.time_step)


def simulate_reference(model: BatchModel, settings: SimulationSettings) -> BatchResult:
    """The same run with the numpy step of :mod:`terramech.sim.dynamics`: the test oracle of the kernel.

    Every rover steps in lockstep (a finished one is frozen); far slower than
    :func:`simulate`, and only for tests and benchmarks.
    """
    from .batch import summary_dict

    if any(m.is_wong_reece for m in model.wheel_models):
        raise NotImplementedError("simulate_reference runs the white paper's wheel model only; the Wong-Reece "
                                  "model runs in the compiled kernel (simulate)")
    dt = settings.time_step
    b, w = model.wheel.diameter.shape
    state = State.at_rest(model)
    end = model.terrain.length - model.axle_offset[:, -1]        # front axle at the end of the path
    active = np.ones(b, dtype=bool)
    termination = np.array(["time_limit"] * b, dtype=object)
    stuck_for = np.zeros(b)
    stalled_for = np.zeros(b)
    stuck_position = np.full(b, np.nan)
    driven = model.stall_torque > 0.0
    totals = {name: np.zeros((b, w)) for name in ("battery", "motor", *ENERGY_TERMS)}
    regime_steps = np.zeros((b, w, len(REGIMES)))
    codes = np.arange(len(REGIMES), dtype=np.int8)
    active_steps = np.zeros(b)
    slip_sum = np.zeros((b, w))
    overloaded_steps = np.zeros((b, w), dtype=np.int64)
    max_sinkage = np.zeros((b, w))
    motor_limited = np.zeros((b, w))
    capped = np.zeros(b, dtype=np.int64)
    iterations = np.zeros(b)
    duration = np.zeros(b)
    elevation0 = model.terrain.elevation_at(state.position)
    records = []
    for k in range(step_count(settings)):
        state, ch = step(model, state, dt, active)
        live = active[:, None]
        wdt = dt * live
        totals["battery"] += ch["battery_power"] * wdt
        totals["motor"] += ch["motor_power"] * wdt
        for term in ENERGY_TERMS:
            totals[term] += ch[f"{term}_power"] * wdt
        regime = ch["regime"]
        regime_steps += (regime[..., None] == codes) & live[..., None]
        active_steps += active
        slip_sum += ch["slip"] * live
        overloaded_steps += ch["overloaded"] & live
        motor_limited += ch["motor_limited"] & live
        capped += ch["capped"] & active
        iterations += ch["iterations"] * active
        np.maximum(max_sinkage, ch["sinkage"] * live, out=max_sinkage)
        duration = np.where(active, (k + 1) * dt, duration)
        if settings.record and k % settings.record_every == 0:
            records.append(_record(model, state, ch, totals["battery"].sum(axis=1)))
        spinning = np.all((regime == REGIMES.index("spin")) | ~driven, axis=1) & driven.any(axis=1)
        slow = np.abs(state.speed) < settings.stuck_speed
        stuck_for = np.where(active & slow & spinning, stuck_for + dt, 0.0)
        done = active & (state.position >= end)
        termination[done] = "completed"
        stuck = active & ~done & (stuck_for >= settings.stuck_time - 1e-9)
        termination[stuck] = "stuck"
        stuck_position = np.where(stuck, state.position, stuck_position)
        # stalled: at rest, no driven wheel propels (each in stall or spin, not all spinning: that is stuck), and
        # those in stall are at their motor's limit: it cannot start again
        held = np.all(((regime == REGIMES.index("stall")) & ch["motor_limited"]) | (regime == REGIMES.index("spin"))
                      | ~driven, axis=1) & driven.any(axis=1) & ~spinning
        stalled_for = np.where(active & slow & held, stalled_for + dt, 0.0)
        stalled = active & ~done & ~stuck & (stalled_for >= settings.stuck_time - 1e-9)
        termination[stalled] = "stalled"
        active &= ~(done | stuck | stalled)
        if not active.any():
            break
    kinetic = 0.5 * model.mass * state.speed**2 + 0.5 * (model.inertia * state.angular_speed**2).sum(axis=1)
    potential = model.weight * (model.terrain.elevation_at(state.position) - elevation0)
    summaries = [summary_dict(
        termination=str(termination[i]), distance=float(state.position[i]), duration=float(duration[i]),
        battery=float(totals["battery"][i].sum()), motor=float(totals["motor"][i].sum()),
        losses={t: float(totals[t][i].sum()) for t in ENERGY_TERMS}, max_sinkage=float(max_sinkage[i].max()),
        slip_sum=float(slip_sum[i].sum()), wheel_steps=float(active_steps[i]) * w,
        regime_steps=[float(regime_steps[i, :, c].sum()) for c in range(len(REGIMES))],
        overloaded=int(overloaded_steps[i].sum()),
        stuck_position=None if np.isnan(stuck_position[i]) else float(stuck_position[i]),
        final_speed=float(state.speed[i]), kinetic=float(kinetic[i]), potential=float(potential[i]),
        motor_limited=float(motor_limited[i].sum()), driven_steps=float(active_steps[i]) * float(driven[i].sum()),
        capped=int(capped[i]), iterations=float(iterations[i]), steps=float(active_steps[i]))
        for i in range(b)]
    timeseries = {}
    if records:
        timeseries = {name: np.stack([r[name] for r in records]) for name in records[0]}
    return BatchResult(names=list(model.names), wheel_names=list(model.wheel_names),
                       termination=[s["termination"] for s in summaries], summary=summaries,
                       timeseries=timeseries, units={**ROVER_CHANNELS, **WHEEL_CHANNELS}, terrain=model.terrain)


RECORD_LIMIT = 4 * 2**30  # bytes of recorded channels a run may hold in memory


def _check_recording_size(rows: int, rovers: int, wheels: int) -> None:
    """Refuse, before the run, a recording that would not fit in memory (a big batch, every step)."""
    size = rows * rovers * (len(ROVER_CHANNELS) + wheels * len(WHEEL_CHANNELS)) * 8
    if size > RECORD_LIMIT:
        from ..errors import ParameterError

        raise ParameterError(
            f"SimulationSettings.record: recording {rows} rows of {rovers} rovers would take about "
            f"{size / 2**30:.1f} GiB (at most {RECORD_LIMIT / 2**30:.0f} GiB); set record=False for a batch, "
            "or record_every to a larger step count", field="record")


def _record(model: BatchModel, state: State, ch: dict, energy) -> dict:
    return {
        "time": np.full(state.position.shape, state.time),
        "position": state.position.copy(),
        "elevation": model.terrain.elevation_at(state.position),
        "speed": state.speed.copy(),
        "target_speed": ch["target_speed"],
        "slope": ch["slope"],
        "energy": energy.copy(),
        "normal_load": ch["normal_load"],
        "sinkage": ch["sinkage"],
        "slip": ch["slip"],
        "tractive_force": ch["tractive_force"],
        "resistance": ch["resistance"],
        "motor_torque": ch["motor_torque"],
        "brake_torque": ch["brake_torque"],
        "angular_speed": state.angular_speed.copy(),
        "regime": ch["regime"],
    }
