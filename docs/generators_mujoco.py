"""Generated regions of docs/mujoco.md and the MuJoCo section of docs/performance.md.

``mujoco-example`` is the example script itself; ``mujoco-robustness`` runs a standing start of
an LRV-class rover at four step sizes; ``bench-mujoco`` is filled from
``benchmarks/results/bench_mujoco.json`` (written by ``benchmarks/bench_mujoco.py``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent


def mujoco_example() -> str:
    text = (ROOT / "examples" / "mujoco_host.py").read_text(encoding="utf-8")
    return "```python\n" + text + "```\n"


def _rover(dt):
    import mujoco

    from terramech.mujoco import Terramechanics

    bodies = "".join(
        f'<body name="wheel_{n}" pos="{x} {y} 0"><joint name="axle_{n}" type="hinge" axis="0 1 0"/>'
        f'<geom type="cylinder" size="0.409 0.115" euler="90 0 0" mass="10"/></body>'
        for n, x, y in (("fl", 1.145, 0.915), ("fr", 1.145, -0.915), ("rl", -1.145, 0.915), ("rr", -1.145, -0.915)))
    motors = "".join(f'<motor joint="axle_{n}" gear="1"/>' for n in ("fl", "fr", "rl", "rr"))
    model = mujoco.MjModel.from_xml_string(
        f"""<mujoco><option timestep="{dt}" gravity="0 0 -1.62"/><worldbody>
        <geom name="ground" type="plane" size="100 100 0.1"/>
        <body name="chassis" pos="0 0 0.42"><freejoint/><geom type="box" size="1.5 0.7 0.1" mass="660" pos="0 0 0.3"/>
        {bodies}</body></worldbody><actuator>{motors}</actuator></mujoco>""")
    host = Terramechanics(model, [f"wheel_{n}" for n in ("fl", "fr", "rl", "rr")], soil="lunar-white-paper",
                          leading=[True, True, False, False])
    return model, mujoco.MjData(model), host


def _standing_start(dt):
    model, data, host = _rover(dt)
    for _ in range(int(round(1.0 / dt))):
        host.step(data)
    settled = host.sinkage.copy()
    data.ctrl[:] = 40.0
    previous, jump = host.slip.copy(), 0.0
    for _ in range(int(round(5.0 / dt))):
        host.step(data)
        jump = max(jump, float(np.max(np.abs(host.slip - previous))))
        previous = host.slip.copy()
    return data.qvel[0], jump, settled


def mujoco_robustness() -> str:
    reference, _, _ = _standing_start(1e-4)
    lines = ["| step | speed after 5 s | vs the 0.1 ms run | largest slip change in one step |",
             "|---|---|---|---|"]
    for dt in (1e-4, 1e-3, 5e-3, 1e-2):
        speed, jump, _ = _standing_start(dt)
        lines.append(f"| {dt * 1e3:g} ms | {speed:.4f} m/s | {100.0 * (speed / reference - 1.0):+.3f} % | "
                     f"{jump:.4f} |")
    return "\n".join(lines) + "\n"


def bench_mujoco() -> str:
    b = json.loads((ROOT / "benchmarks" / "results" / "bench_mujoco.json").read_text(encoding="utf-8"))
    m = b["machine"]
    return "\n".join([
        f"Latest run (`python benchmarks/bench_mujoco.py --json`) on {m['cpu']}, {m['cpus']} CPUs, Python "
        f"{m['python']}, MuJoCo {b['mujoco']}; CPU time per rover-step (four wheels, {b['timestep'] * 1e3:g} ms "
        f"steps), medians of {b['rounds']} interleaved rounds:",
        "",
        "| | MuJoCo's share | terramech's share | goal for terramech's share |",
        "|---|---|---|---|",
        f"| one rover (`mj_step1`, `apply`, `mj_step2`) | {b['split_us']:.1f} µs | "
        f"**{b['terramech_share_us']:.1f} µs** (`apply` alone {b['apply_us']:.1f} µs) | "
        f"≤ {b['target_serial_us']:g} µs |",
        f"| batch of {b['nsim']} (`mujoco.batch`, persistent, 1 thread) | {b['batch_engine_us']:.1f} µs | "
        f"**{b['batch_terramech_share_us']:.1f} µs** | ≤ {b['target_batch_us']:g} µs |",
        f"| baseline: four `WheelResistance.evaluate(load, slip=, slip_angle=)` calls | | "
        f"{b['public_api_us']:.0f} µs: the host is **{b['speedup_over_public_api']:.0f}×** faster | |",
        "",
        f"One hosted rover runs at {b['real_time_per_cpu_s']:.0f}× real time per CPU-second.",
    ]) + "\n"


GENERATORS = {"mujoco-example": mujoco_example, "mujoco-robustness": mujoco_robustness,
              "bench-mujoco": bench_mujoco}
