import sys, numpy as np
exec(open('/work/notes/exp.py').read().split('eng, tr, cpu = run(a.dt)')[0].replace("SimOptions(timestep_s=dt)", "SimOptions(timestep_s=dt, limit_timeconst_s=2*dt)"))
eng, tr, cpu = run(a.dt)
t = np.arange(int(round(3.5/a.dt))) * a.dt
cmd = executed_commands(P, t, 3.5, 0.04, MotorSpec(100.0, 80.0, 320.0, 0.5))
tr2, states = eng.run_with_states(cmd, (0.05, 0.3))
qs = states[:, :, 1 + eng._spool_qpos]
viol = (tr2.cable_length + qs + 0.01) - eng.model.tendon_range[:, 1]
w = int(round(0.01 / a.dt)); L = tr.cable_length; speed = -(L[:, w:] - L[:, :-w]) / 0.01 * 1000
Tt = tr.tendon_force > 1e-6; ct = np.cumsum(np.pad(~Tt, ((0,0),(1,0),(0,0))), axis=1); taut = (ct[:, w+1:] - ct[:, 1:-w]) == 0
sp = np.where(taut, speed, 0).max(axis=(1,2))
T = tr.tendon_force; cs = np.cumsum(np.pad(T, ((0, 0), (1, 0), (0, 0))), axis=1); Tavg = (cs[:, w:] - cs[:, :-w]) / w
over = np.degrees(np.abs(tr.joint_angle) - eng.model.jnt_range[:eng.n_units, 1]).max(axis=(1, 2))
print(f"dt {a.dt} cpu {cpu:.2f} div {tr.diverged.sum()} taut speed max {sp.max():.0f} median-of-max {np.median(sp):.0f} frac>84 {np.mean(sp>84):.2f} | stretch max {viol.max()*1000:.2f} mm | T peak {T.max():.0f} avg10 {Tavg.max():.0f} | overshoot max {over.max():.1f}")
