#!/usr/bin/env bash
# The runs pinned at ed9561c. From that commit's checkout, with insertbench installed from it
# (or PYTHONPATH=<checkout>), and RUNS a folder holding this folder's logs.
RUNS=${RUNS:?set RUNS to the folder of the logs}
python -m insertbench eval --policy pose-servo --tasks all --episodes 100 --workers 1 \
  --out "$RUNS/pose-servo.json" --resume --quiet &
python benchmarks/noise_map.py --workers 1 --reference "$RUNS/pose-servo.json" \
  --out "$RUNS/noise_map.jsonl" --resume --figure "$RUNS/noise_map.png" &
wait
