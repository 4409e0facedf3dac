"""The automatic assembly planner: from start and target part poses to phased robot goals.

``goal.plan = "auto"`` in a physics scenario (:mod:`planning.scenario`) or
``assembly-sim plan SCENARIO --out plan.toml`` (``assembly_sim.plan_command``) hands the
scenario's parts, targets, robots and eps to :func:`planner.plan_assembly`, which returns
phases of one goal segment per robot (``[[goal.phases]]``: polylines, arcs, holds). The
modules, from the bottom up:

- :mod:`geometry`: convex polygons, discs, blocked segments, shortest paths around
  obstacles (visibility graph, A*);
- :mod:`shapes`: a part's outline, symmetry, and where two disc robots push it without
  losing it (:meth:`shapes.PartShape.push_contacts`) or turn it in place
  (:meth:`shapes.PartShape.turn_contacts`);
- :mod:`timing`: how fast an ensemble follows its goals, from the eps;
- :mod:`timeline`: the phases under construction;
- :mod:`planner`: the plan (teams, order, approach, turn, push, settle);
- :mod:`fragment`: the plan as scenario goal phases and as TOML;
- :mod:`closed`: the plan run closed loop (``goal.plan = "closed"``): checked against the
  observed part poses at checkpoints, and planned again from them when a part strays.

How the plan respects the ensemble. Every robot receives the same global command scaled
by its own eps, so the planner never commands a robot: it moves goals, and the ensemble
feedback closes each robot's error at a rate set by its eps (time constant about
``1.5 n / (c eps_i)`` control steps for n robots and translate gain c, measured on the
physics plant). So (i) each phase moves its goals no faster than its slowest robot can
follow within the phase's lag budget (large for free travel, tenths of a unit for pushes
and turns), and holds them still for a few time constants of that robot before the next
phase relies on it having arrived; (ii) the two robots that push a part move their goals
rigidly together, at one speed, and are paired by eps, so their lags agree and the part
is not twisted; (iii) robots keep clear of parts by more than the lag they may cut
corners by (travel slows down where paths pass near parts or waiting robots), and robots
that wait stand back from their parts, because every other robot's error moves them too
(the global command is shared). Pushes are chosen where they hold under that jiggle: on a
corner of the part (it self-aligns) or on a face centred on its pivot, never on a
slanted face or near a corner.
"""
