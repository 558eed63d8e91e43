# @package _global_
# Half the device buffer (E_max = 1e-6 J): uploads need more charging.
scenario:
  name: tight_emax
env:
  e_max: 1.0e-6
