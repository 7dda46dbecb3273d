"""Host terramech's wheel law in MuJoCo: a four-wheel rover drives 10 s across a rough height field."""

import mujoco
import numpy as np

from terramech.mujoco import HeightField, Terramechanics

terrain = HeightField(np.random.default_rng(0).uniform(0.0, 0.15, (41, 41)), x_half=20.0, y_half=20.0)
corners = {"fl": (1.1, 0.9), "fr": (1.1, -0.9), "rl": (-1.1, 0.9), "rr": (-1.1, -0.9)}
wheels = "".join(f'<body name="{n}" pos="{x} {y} 0"><joint name="axle_{n}" type="hinge" axis="0 1 0"/>'
                 f'<geom type="cylinder" size="0.409 0.115" euler="90 0 0" mass="10"/></body>'
                 for n, (x, y) in corners.items())
motors = "".join(f'<velocity joint="axle_{n}" kv="400" forcerange="-150 150"/>' for n in corners)
model = mujoco.MjModel.from_xml_string(f"""<mujoco><option timestep="0.002" gravity="0 0 -1.62"/>
  <asset>{terrain.asset_xml()}</asset><worldbody>{terrain.geom_xml()}
  <body name="chassis" pos="-15 0 0.75"><freejoint/><geom type="box" size="1.5 0.7 0.1" mass="660" pos="0 0 0.3"/>
  {wheels}</body></worldbody><actuator>{motors}</actuator></mujoco>""")
terrain.fill(model)                                   # the elevations into the compiled height field
host = Terramechanics(model, list(corners), soil="lunar-white-paper", leading=[True, True, False, False])
data = mujoco.MjData(model)
data.ctrl[:] = 2.0 / 0.409                            # rim speed 2 m/s
while data.time < 10.0:
    host.step(data)                                   # mj_step1, the wheels' wrenches, mj_step2
print(f"x = {data.qpos[0]:.2f} m, speed {data.qvel[0]:.2f} m/s")
for name, value in host.results().items():
    print(f"{name:15s}", np.array2string(np.asarray(value, dtype=float), precision=3))
