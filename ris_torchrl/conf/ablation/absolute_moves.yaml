# @package _global_
# The paper's absolute moves (deviation 12); the actor's gradient then moves every parameter,
# since with `charge` the moves would stay at the initial output (hovering).
algo:
  name: ipdqn-absolute-moves
  actor_trains: all
env:
  move_frame: absolute
