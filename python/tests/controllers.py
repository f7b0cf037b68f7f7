"""Python controllers used by the tests (named ``py:controllers:...`` in study files)."""

import math


class Toward:
    """Turns to the target and drives at it (stops at nothing: no wall following)."""

    def step(self, obs):
        self.state = "toward"
        return 0.3, 2.0 * obs.target_bearing


class Noisy:
    """A random walker: draws from the rng bugnav gives it, so its runs follow the seed."""

    def step(self, obs):
        return 0.2, float(self.rng.normal(0.0, 1.0))


class Watcher:
    """Records what it sees (for the observation tests)."""

    robot = "any"
    seen = []

    def step(self, obs):
        Watcher.seen.append(
            (obs.tick, obs.ranges.copy(), obs.ray_angles.copy(), obs.target_range, obs.x, obs.y)
        )
        return 0.0, 0.0


class Raises:
    """Raises at tick 5."""

    def step(self, obs):
        if obs.tick == 5:
            raise ZeroDivisionError("raised at tick 5")
        return 0.1, 0.0


class BadReturn:
    """Returns something that is not (v, omega)."""

    def step(self, obs):
        return "fast"


class GivesUp:
    """Declares the target unreachable at tick 3."""

    def step(self, obs):
        self.unreachable = obs.tick >= 3
        return 0.0, 0.0


class OmniOnly:
    """Needs the ring."""

    robot = "omni"

    def step(self, obs):
        return 0.0, 0.0 if math.isinf(obs.ranges[0]) else 0.1
