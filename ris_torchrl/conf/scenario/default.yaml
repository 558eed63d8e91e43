# @package _global_
# The default scenario: 10 IoTDs on layout 0 in 400 m x 400 m, one 8 x 8 RIS at the centre.
scenario:
  name: default
