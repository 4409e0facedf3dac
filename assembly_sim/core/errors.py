"""The two kinds of failure a user sees, each a one-line message.

``ScenarioError``: input rejected before anything ran (exit code 2). ``RunError``: the run
failed while running (exit code 3); the message names the step and the robot or part.
"""

from __future__ import annotations

__all__ = ["Interrupted", "RunError", "ScenarioError"]


class ScenarioError(ValueError):
    """Bad user input: a one-line message meant to be printed as is (exit code 2)."""


class RunError(RuntimeError):
    """A run that failed while running: one line naming the step and robot or part (exit 3)."""


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM, raised where the program is (exit code 128 + ``signum``).

    A ``KeyboardInterrupt``, so every cleanup written for Ctrl-C also runs on SIGTERM.
    """

    def __init__(self, signum: int) -> None:
        import signal

        super().__init__(signal.Signals(signum).name)
        self.signum = signum
