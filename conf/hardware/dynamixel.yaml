# Two Dynamixel X-series servos (protocol 2.0) on spools instead of the twin: `spirob-olr hardware run`
# streams the exported files to them (safety limits in the driver, slack on exit); record the overhead
# video yourself and evaluate it with `spirob-olr hardware evaluate VIDEO`. Everything else as in sim.
defaults:
  - sim
  - _self_

backend: dynamixel
dry_run: true         # flip to false once port, IDs, spool radius and directions are checked
