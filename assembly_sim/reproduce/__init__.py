"""``assembly-sim reproduce``: the thesis' experiments, figures and a claim-by-claim report."""
