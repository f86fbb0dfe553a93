"""mvp_tasks: Multi-View Picking (Morrison, Corke, Leitner, ICRA 2019) as a ManiSkill3 benchmark.

``import mvp_tasks.tasks`` registers the ``ClutterBin-v1`` task with ManiSkill (the Hydra
``task`` group's target does it for the experiments). The numeric core (``mapping``,
``planning``, the inference part of ``perception``, ``arm.timing`` and ``arm.clearance``) never
imports sapien or mani_skill; ``tests/core/test_no_simulator_imports.py`` checks it.
"""

__version__ = "0.1.0"
