"""``insertbench reproduce``: the paper's Tables I-IV from one command, resumable, on this
machine or a Ray cluster (docs/reproduce.md). Demonstrations -> training -> evaluation ->
tables, for every method with a registered training recipe (``insertbench.reproduce.recipes``)."""
