#!/usr/bin/env bash
# The run pinned at ed9561c: the noise map (MetalPart only, whose physics 26bfd5e left as it
# was). From that commit's checkout, with insertbench installed from it (or
# PYTHONPATH=<checkout>), and RUNS a folder holding this folder's logs. The pose-servo log
# here stopped at 646 lines when Plug's physics changed (26bfd5e, where pose-servo runs
# again): it is kept as the noise map's reference for its k = 1 cells, not continued.
RUNS=${RUNS:?set RUNS to the folder of the logs}
python benchmarks/noise_map.py --workers 1 --reference "$RUNS/pose-servo.json" \
  --out "$RUNS/noise_map.jsonl" --resume --figure "$RUNS/noise_map.png"
