import sys, dataclasses, numpy as np
sys.path.insert(0, '/work/main/src')
from spirob_olr.robot import design as D
from spirob_olr.robot.mjcf import SceneSpec, SimOptions
from spirob_olr.sim.engine import RolloutEngine
from spirob_olr.actuation import MotorSpec, motor_positions, DEFAULT_BOUNDS, executed_commands
fac = float(sys.argv[2]); dt = float(sys.argv[1]); zeta = float(sys.argv[3]) if len(sys.argv) > 3 else 0.13
orig = D.UnitGeometry.from_design.__func__
def patched(cls, d):
    u = orig(cls, d); return dataclasses.replace(u, channel_inset=u.channel_inset * fac)
D.UnitGeometry.from_design = classmethod(patched)
d = D.SpiralDesign(length_m=0.44, base_width_m=0.1, tip_width_m=0.03, clamped_units=1, density_kg_m3=1210, damping_ratio=zeta)
eng = RolloutEngine(SceneSpec(design=d, sim=SimOptions(timestep_s=dt)))
motor = MotorSpec(100.0, 80.0, 320.0, 0.5); n = int(3.5/dt); t = np.arange(n)*dt
lim = d.units().joint_limit
rng = np.random.default_rng(0); P = DEFAULT_BOUNDS.lower + rng.random((24, 24)) * (DEFAULT_BOUNDS.upper - DEFAULT_BOUNDS.lower)
cases = {"curl": motor_positions(np.tile([1.0, 0.0], (1, 351, 1)), t, motor), "cocon": motor_positions(np.tile([0.9, 0.9], (1, 351, 1)), t, motor),
         "random": executed_commands(P, t, 3.5, 0.04, motor)}
for name, cmd in cases.items():
    tr = eng.run(cmd, (0.3, 0.3)); j = np.degrees(tr.joint_angle)
    over = (np.abs(j) - np.degrees(lim)).max(axis=(1, 2)); tail = j[:, int(2.5/dt):].std(axis=1).max(axis=1)
    print(f"{name:6s} dt {dt} inset x{fac} zeta {zeta}: div {tr.diverged.sum()} overshoot max {over.max():.1f} med {np.median(over):.1f} deg; last-1s joint std max {np.median(tail):.1f} deg; T peak {tr.tendon_force.max():.0f}")
