"""The hardware protocol of the paper, with a simulated twin.

Refined parameter vectors become 100 Hz tendon-displacement files, rescaled
in time to respect the motors' rate limit (:mod:`.export`); rescaled trials
are re-verified in simulation (:mod:`.verify`); a runner streams them to a
:class:`~.drivers.MotorDriver` (the MuJoCo twin, or Dynamixel servos through
``dynamixel-sdk``) with the safety limits enforced in the driver
(:mod:`.runner`); overhead videos are evaluated with OpenCV: grid
calibration, object tracking, release and release velocity, success
(:mod:`.calibration`, :mod:`.tracking`, :mod:`.video_eval`).

Submodules are imported on use (OpenCV and the SDK are not needed to read a
config).
"""
