timestep_s: 0.002
integrator: implicitfast
solver: Newton
cone: elliptic
impratio: 10.0
iterations: 50
slack_fraction: 0.5
