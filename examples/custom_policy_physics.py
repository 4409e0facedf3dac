"""Your own policy on the physics plant: a class with ``reset`` and ``act``.

Run:  python examples/custom_policy_physics.py [--out DIR]

The run loop asks ``act(observation)`` for one command at a time (``observation.stage``
= 0, 1, 2, ...) and ends the control step when it answers None, so a policy may send any
sequence of global commands. This one turns three times by a third of the scenario's
quarter turn, then drives the translation the ensemble controller would send from the
headings it then sees. It runs on the pymunk world of the bundled hexagon scenario,
beside the built-in controller (a turn, then a translation), and prints both.
"""

from __future__ import annotations

import math

from _size import out_dir, size

import assembly_sim as sim
from assembly_sim.control.ensemble import EnsemblePolicy
from assembly_sim.features.calibration import initial_belief


class TurnThriceThenDrive:
    """Each control step: three turns of ``turn / 3``, then the controller's translation."""

    def __init__(self, scenario: sim.Scenario) -> None:
        belief = initial_belief(scenario.calibration, scenario.robots.epsilons())
        self.controller = EnsemblePolicy.from_control(scenario.control, belief)
        self.turn = scenario.control.turn / 3
        self.steps = 0

    def reset(self) -> None:
        self.steps = 0

    def act(self, obs: sim.Observation) -> sim.Command | None:
        if obs.stage < 3:
            return sim.Turn(self.turn)
        if obs.stage == 3:
            self.steps += 1
            return sim.Translate(float(self.controller.translation(obs)))
        return None  # the control step is over


def main() -> None:
    out = out_dir(__doc__.splitlines()[0])
    scenario = sim.load("assembly_hexagon", {"steps": size(2600, 40),
                                             "record.poses_every": size(10, 2)})
    policy = TurnThriceThenDrive(scenario)
    assert isinstance(policy, sim.Policy)  # the protocol: reset() and act()
    mine = sim.run(scenario, policy=policy, progress="auto")
    builtin = sim.run(scenario, progress="auto")
    for name, result in (("turn thrice, then drive", mine), ("ensemble controller", builtin)):
        s = result.summary
        a = s["assembly"]
        print(f"{name:>24}: mean distance to goals {s['initial_error']:.3g} -> "
              f"{s['final_error']:.3g}, corner spread {a['corner_spread']:.3g}, "
              f"{'assembled' if a['success'] else 'not assembled'}")
    kinds = mine.history["command_kind"][:8].tolist()
    print(f"first commands sent (0 turn, 1 translate): {kinds}; "
          f"{policy.steps} control steps, {math.degrees(policy.turn):.0f} deg per turn")
    if out is not None:
        mine.plot("trajectories").savefig(out / "turn_thrice_trajectories.png")
        builtin.plot("final").savefig(out / "controller_final.png")
        print(f"wrote {out}/turn_thrice_trajectories.png, {out}/controller_final.png")


if __name__ == "__main__":
    main()
