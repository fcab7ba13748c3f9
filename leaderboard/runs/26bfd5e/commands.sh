#!/usr/bin/env bash
# The runs on tasks v1 as of 26bfd5e (Plug's multi-contact fix), logs in this folder. Two queues,
# one core each; every step resumes from its log. RUNS: a folder holding this folder's logs;
# CHECKOUT_26BFD5E and CHECKOUT_FB627E2: checkouts of those commits (PYTHONPATH is set to each).
RUNS=${RUNS:?set RUNS to the folder of the logs}
A=${CHECKOUT_26BFD5E:?set CHECKOUT_26BFD5E to a checkout of 26bfd5e}
B=${CHECKOUT_FB627E2:?set CHECKOUT_FB627E2 to a checkout of fb627e2}
# Queue 1: pose-servo. (scripted's Plug rerun is finished: results/scripted-plug.json; the
# leaderboard takes scripted's other five tasks from results/scripted.json, 661ff61, whose task
# records are the current ones.)
queue1() {
  cd "$A" && PYTHONPATH="$A" python -m insertbench eval --policy pose-servo --tasks all --episodes 100 --workers 1 \
    --out "$RUNS/pose-servo.json" --resume --quiet
}
# Queue 2 (../ed9561c's noise map, before it, is finished): the envelope's two parts and its
# compliance ablation (issue 19 items 11 and 2), then random and blind-push. The envelope's
# cells up to 0.01 mm's 0.1 deg about x ran at 26bfd5e, the next two started at b80c06b, the
# rest run at fb627e2; from b80c06b --stop-at-zero ends each curve at its first 0/16 cell.
# Between these commits no task's physics, assets or noise changed (equal task records) and
# neither did the expert: only the leaderboard, the figure and the map's runner.
queue2() {
  cd "$B" && PYTHONPATH="$B" python benchmarks/envelope.py --modes aloha --clearances 0.28,0.08,0.01 --workers 1 \
    --stop-at-zero --out "$RUNS/envelope-aloha.jsonl" --resume --figure "$RUNS/envelope-aloha.png"
  cd "$B" && PYTHONPATH="$B" python benchmarks/envelope.py --modes rcc,stiff --clearances 0.08 --workers 1 \
    --stop-at-zero --out "$RUNS/envelope-modes.jsonl" --resume --figure "$RUNS/envelope-modes.png"
  # (From 2026-12-25 the ablation ran alone, with queue 1 stopped after MetalPart 0.01 mm's id split,
  # on ABLATION_WORKERS=2; the number of workers does not change a cell's episodes.)
  cd "$B" && PYTHONPATH="$B" python benchmarks/envelope.py --ablation --clearances 0.08 --lateral-mm 0,0.5,1 \
    --tilt-deg 0,0.25,0.5,1 --workers "${ABLATION_WORKERS:-1}" --stop-at-zero --out "$RUNS/envelope-ablation.jsonl" --resume \
    --figure "$RUNS/envelope-ablation.png"
  for p in random blind-push; do
    cd "$A" && PYTHONPATH="$A" python -m insertbench eval --policy $p --tasks all --episodes 100 --workers 1 \
      --out "$RUNS/$p.json" --resume --quiet
  done
}
# Queue 3 (started beside the two, 2026-12-25): pose-servo on USB-C's id split alone, so that issue 19's
# item 12 has it before queue 1 gets there (same commit and seeds: queue 1 repeats these episodes).
queue3() {
  cd "$A" && PYTHONPATH="$A" python -m insertbench eval --policy pose-servo --tasks USBC-v1 --splits id --episodes 100 \
    --workers 1 --out "$RUNS/pose-servo-usbc-id.json" --resume --quiet
}
# (A running bash reads its script as it goes: replace this file, never edit it in place.)
# One queue alone: QUEUES=1, 2 or 3 (default: 1 and 2).
case "${QUEUES:-12}" in
  1) queue1 ;;
  2) queue2 ;;
  3) queue3 ;;
  *) queue1 & queue2 & wait ;;
esac
