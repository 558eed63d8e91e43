# @package _global_
# The env's reward without the potential-based AoI shaping (loops.learning_reward).
algo:
  name: ipdqn-no-shaping
  aoi_shaping: false
