"""Tolerances and step sizes of the Panda driver (``arm.panda``, ``arm.reaching``, ``arm.grasping``)."""

#: Arm joints of the Panda (the two finger joints follow).
N_ARM = 7
#: A motion has converged when every joint is this close to its target and nearly still
#: (loose enough for the sag a held object causes; the start pose waits for a tighter fit).
CONVERGED_RAD = 3e-3
START_CONVERGED_RAD = 2e-4
STILL_RADPS = 0.02
STILL_FINGER_MPS = 2e-3
#: Fingers this far behind their ramping target, and still, are blocked by what they hold.
BLOCKED_M = 3e-3
#: Hand points closer than this (horizontally) to a wall's inner face count as over the wall:
#: tracking error and PhysX's contact offset (4 mm) together.
WALL_MARGIN_M = 0.01
#: Cartesian spacing of the IK waypoints of a straight-line motion.
PATH_STEP_M = 0.01
PATH_STEP_RAD = 0.05
