# @package _global_
# Twice the devices on the same area (layout 0 of 20 devices).
scenario:
  name: devices20
env:
  n_devices: 20
