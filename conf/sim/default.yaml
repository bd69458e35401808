timestep_s: 0.002
integrator: implicitfast
solver: Newton
cone: elliptic
impratio: 10.0
iterations: 50
slack_fraction: 0.5
contact_timeconst_s: 0.01   # soft contact time constant: 5 steps, so contact-rich releases converge in dt
limit_timeconst_s: 0.004    # joint limits stiffer: they must hold under 60 N of cable tension
