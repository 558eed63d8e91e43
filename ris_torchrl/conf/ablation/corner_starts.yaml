# @package _global_
# Training episodes start at env.uav_start like the evaluation ones (no exploring starts).
algo:
  name: ipdqn-corner-starts
trainer:
  exploring_starts: false
