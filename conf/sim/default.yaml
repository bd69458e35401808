timestep_s: 0.001           # 2 ms is not converged for throws (README, "Solving one condition")
integrator: implicitfast
solver: Newton
cone: elliptic
impratio: 10.0
iterations: 50
slack_fraction: 0.5
contact_timeconst_s: 0.01   # soft contact time constant: 10 steps, so contact-rich releases converge in dt
limit_timeconst_s: 0.004    # 4 steps; joint limits stiffer: they must hold under 60 N of cable tension
