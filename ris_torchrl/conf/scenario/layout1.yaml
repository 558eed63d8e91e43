# @package _global_
# Another draw of the 10 devices' positions.
scenario:
  name: layout1
env:
  layout_seed: 1
