"""Classify the simulator's contacts into what the arm cares about: fixtures struck, objects touched.

Works on any list of contacts shaped like SAPIEN's (hashable ``c.bodies[i]`` with
``.entity.name``, ``c.points[k].impulse``), so it imports nothing from the simulator itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ContactReading:
    """Contact forces over one physics step (N = impulse / step).

    ``fixture_force_n``: the largest force between a robot link and a fixture (bin walls and
    floors, the ground), with that link's name in ``fixture_link`` and the fixture's in
    ``fixture_name``; ``object_force_n``: the largest between a robot link and an object, that
    link's name in ``object_link`` and the object's index in ``object_index`` (None: none);
    ``left_objects`` / ``right_objects``: the indices of the objects each finger presses on
    (over ``touch_force_n``).
    """

    fixture_force_n: float = 0.0
    fixture_link: str = ""
    fixture_name: str = ""
    object_force_n: float = 0.0
    left_objects: frozenset[int] = frozenset()
    right_objects: frozenset[int] = frozenset()
    object_link: str = ""
    object_index: int | None = None

    @property
    def pinched_objects(self) -> frozenset[int]:
        """Objects touching both fingers."""
        return self.left_objects & self.right_objects


class ContactMonitor:
    """Sorts contacts by the entity names of the robot's links, its fingers, fixtures and objects.

    One monitor per scene: it remembers each body's name (``PandaArm`` builds a new one when a
    reset rebuilds the scene)."""

    def __init__(self, robot_names, left_finger_name: str, right_finger_name: str, fixture_names,
                 object_names, touch_force_n: float = 0.1):
        self.touch_force_n = touch_force_n
        self.robot = frozenset(robot_names)
        self.left, self.right = left_finger_name, right_finger_name
        self.fixtures = frozenset(fixture_names)
        self.objects = {name: i for i, name in enumerate(object_names)}
        # body -> its entity's name, cached: a pile has ~160 contacts a step, and reading the
        # names through the simulator's wrappers would dominate the time of a reading
        self._names: dict = {}

    def _name(self, body) -> str:
        name = self._names.get(body)
        if name is None:
            name = self._names[body] = body.entity.name
        return name

    def read(self, contacts, dt_s: float) -> ContactReading:
        fixture_force, fixture_link, fixture_name = 0.0, "", ""
        object_force, object_link, object_index = 0.0, "", None
        left, right = set(), set()
        name = self._name
        for c in contacts:
            bodies = c.bodies
            a, b = name(bodies[0]), name(bodies[1])
            if a in self.robot:
                link, other = a, b
            elif b in self.robot:
                link, other = b, a
            else:
                continue
            is_fixture = other in self.fixtures
            index = self.objects.get(other)
            if not is_fixture and index is None:
                continue  # the robot touching itself
            impulse = np.zeros(3)
            for p in c.points:
                impulse += p.impulse
            force = float(np.linalg.norm(impulse)) / dt_s
            if is_fixture:
                if force > fixture_force:
                    fixture_force, fixture_link, fixture_name = force, link, other
                continue
            if force > object_force:
                object_force, object_link, object_index = force, link, index
            if force < self.touch_force_n:
                continue  # within the contact offset but not pressing
            if link == self.left:
                left.add(index)
            elif link == self.right:
                right.add(index)
        return ContactReading(fixture_force, fixture_link, fixture_name, object_force, frozenset(left),
                              frozenset(right), object_link, object_index)
