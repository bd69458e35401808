import sys, numpy as np
sys.path.insert(0, '/work/main/src')
from spirob_olr.robot.mjcf import SceneSpec, SimOptions
from spirob_olr.sim.engine import RolloutEngine
from spirob_olr.actuation import MotorSpec, motor_positions
dt = float(sys.argv[1]); amp = float(sys.argv[2]) if len(sys.argv) > 2 else 1e-3
motor = MotorSpec(100.0, 80.0, 320.0, 0.5)
rng = np.random.default_rng(1); pert = rng.normal(0, amp, (20, 13))
res = {}
for k in (1, 4):
    eng = RolloutEngine(SceneSpec(sim=SimOptions(timestep_s=dt / k)))
    n = int(round(3.5 / eng.timestep)); t = np.arange(n) * eng.timestep
    cmd = np.repeat(motor_positions(np.tile([0.9, 0.9], (1, 351, 1)), t, motor), 20, axis=0)
    init = np.tile(eng.initial_state((0.4, 0.0)), (20, 1)); init[:, 1:14] += pert
    init[:, 1 + eng._spool_qpos] = cmd[:, 0] * 0.32
    tr = eng.run(cmd, initial_state=init)
    res[k] = tr
    print("dt", eng.timestep, "diverged", tr.diverged.sum(), "tip x end mm", (tr.tip[:, -1, 0] * 1000).round(0)[:10])
same = np.sign(res[1].tip[:, -1, 0]) == np.sign(res[4].tip[:, -1, 0])
print(f"buckle side same at dt and dt/4: {same.sum()}/20; side follows perturbation (sign tip x vs sign of summed perturbation): "
      f"{(np.sign(res[4].tip[:, -1, 0]) == -np.sign(pert.sum(axis=1))).sum()}/20 or {(np.sign(res[4].tip[:, -1, 0]) == np.sign(pert.sum(axis=1))).sum()}/20")
