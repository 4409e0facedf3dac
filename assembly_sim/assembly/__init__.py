"""Parts that should end up somewhere, and runs that see to it.

- :mod:`.targets`: where the parts should end up (``parts[i].target``, ``[[targets]]``
  groups) and the summary's generic ``assembly`` block;
- :mod:`.hexagon`: the demo's hexagon (corner spread, orientation error, its slots and
  the hexagon closest to three diamonds), the special case;
- :mod:`.poses`: rigid poses, frames and the pose distance;
- :mod:`.anchors`: goals anchored to a part's frame, its edges, ways round it;
- :mod:`.supervisor`: closed-loop execution of goal phases on observed part poses, with
  re-plans recorded. It chooses goals only; policy and plant are unchanged.
"""
