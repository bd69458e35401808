import sys, time, numpy as np
sys.path.insert(0, '/work/main/src')
from spirob_olr.robot.mjcf import SceneSpec, SimOptions
from spirob_olr.robot.design import SpiralDesign
from spirob_olr.sim.engine import RolloutEngine
from spirob_olr.actuation import DEFAULT_BOUNDS, MotorSpec, executed_commands
import argparse
ap = argparse.ArgumentParser(); ap.add_argument("--dt", type=float, default=0.002); ap.add_argument("--n", type=int, default=48)
ap.add_argument("--mass", type=float, default=1.0); ap.add_argument("--margin", type=float, default=6.0); ap.add_argument("--fine", type=int, default=0)
ap.add_argument("--cocon", action="store_true")
a = ap.parse_args()
rng = np.random.default_rng(0)
P = DEFAULT_BOUNDS.lower + rng.random((a.n, 24)) * (DEFAULT_BOUNDS.upper - DEFAULT_BOUNDS.lower)
if a.cocon: P[:, 0] = rng.uniform(0.7, 1.0, a.n)  # b0 high: both cables pulled
def run(dt):
    d = SpiralDesign(length_m=0.44, base_width_m=0.1, tip_width_m=0.03, clamped_units=1, density_kg_m3=1210,
                     servo_reflected_mass_kg=a.mass, channel_closure_margin_deg=a.margin)
    eng = RolloutEngine(SceneSpec(design=d, sim=SimOptions(timestep_s=dt)))
    t = np.arange(int(round(3.5/dt))) * dt
    cmd = executed_commands(P, t, 3.5, 0.04, MotorSpec(100.0, 80.0, 320.0, 0.5))
    t0 = time.process_time(); tr = eng.run(cmd, (0.05, 0.3)); return eng, tr, time.process_time() - t0
eng, tr, cpu = run(a.dt)
w = int(round(0.01 / a.dt)); L = tr.cable_length
speed = -(L[:, w:] - L[:, :-w]) / 0.01 * 1000
Tt = tr.tendon_force > 1e-6; ct = np.cumsum(np.pad(~Tt, ((0,0),(1,0),(0,0))), axis=1); taut = (ct[:, w+1:] - ct[:, 1:-w]) == 0
speed = np.where(taut, speed, 0.0)
T = tr.tendon_force; cs = np.cumsum(np.pad(T, ((0, 0), (1, 0), (0, 0))), axis=1); Tavg = (cs[:, w:] - cs[:, :-w]) / w
over = np.degrees(np.abs(tr.joint_angle) - eng.model.jnt_range[:eng.n_units, 1]).max(axis=(1, 2))
print(f"dt {a.dt} cpu {cpu:.2f}s div {tr.diverged.sum()} | cable shortening 10ms max {speed.max():.1f} p99-of-max {np.percentile(speed.max(axis=(1,2)), 99):.1f} mm/s"
      f" | tension peak {T.max():.0f} 10ms-avg max {Tavg.max():.0f} N | overshoot max {over.max():.1f} med {np.median(over):.1f} deg")
if a.fine:
    _, tf, _ = run(a.dt / a.fine)
    err = np.linalg.norm(tr.body[:, -1] - tf.body[:, -1], axis=-1).max(axis=-1) * 1000
    print(f"  end-body diff vs dt/{a.fine}: median {np.median(err):.2f} mm p90 {np.percentile(err, 90):.2f} max {err.max():.2f}; tip speed diff median "
          f"{np.median(np.abs(np.linalg.norm(np.diff(tr.tip[:, -2:],axis=1),axis=-1)/a.dt - np.linalg.norm(np.diff(tf.tip[:, -2:],axis=1),axis=-1)/(a.dt/a.fine))):.3f}")
m = eng.model
import mujoco
Lc = m.tendon_range[:, 1]
path = L + 0  # robot side
q = tr.cable_length  # placeholder
print("robot-side max minus (Lc - gap - q): need spool")
